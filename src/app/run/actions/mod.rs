//! The run's own actions (see [`super::action::Action`]).

mod bulk;

pub use bulk::BulkActions;
