//! A 3D replay of a run in the browser: `rapier-rods view OUT_DIR` writes one
//! self-contained `OUT_DIR/viewer.html` (three.js, the viewer's script and the run's data
//! inlined; nothing is fetched when it is opened).
//!
//! The run folder must hold `geometry.json` (the rods' and walls' shapes, written by every
//! run; see [`geometry`] for its fields) and `trajectory.csv`; `summary.json`, if present,
//! gives the title. [`ViewerInput::load`] reads them, [`write_viewer`] writes the page.
//!
//! **Size.** Frame data take [`data::BYTES_PER_ROD_FRAME`] bytes per rod and frame (f32
//! positions, i16 quaternions, f32 speeds, base64 in the page: 4/3 of that). Above
//! [`ViewerOptions::max_data_bytes`] (default [`DEFAULT_MAX_DATA_BYTES`], 32 MiB: a page of
//! about 43 MiB, which a browser opens in a few seconds) every k-th frame is kept, with the
//! last, and [`ViewerReport::note`] says so.

pub mod data;
pub mod frames;
pub mod geometry;
pub mod html;

pub use frames::Frame;
pub use geometry::{write_geometry_json, RodRecord, RunGeometry, WallRecord};

use crate::app::output::{write_atomic, OutputError};
use std::path::{Path, PathBuf};

/// Default budget of frame data in the page (bytes, before base64).
pub const DEFAULT_MAX_DATA_BYTES: usize = 32 << 20;
/// Largest budget accepted (bytes): base64 of it stays below the longest string a browser's
/// JavaScript engine holds (about 512 Mi characters in Chromium).
pub const MAX_DATA_BYTES_LIMIT: usize = 256 << 20;

/// What the viewer replays: the shapes and the frames of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewerInput {
    /// Shown at the top of the page.
    pub title: String,
    /// The rods and walls.
    pub geometry: RunGeometry,
    /// The frames, in time order; each holds an entry for every rod, and says which are present.
    pub frames: Vec<Frame>,
}

/// How to write the page.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewerOptions {
    /// Budget of frame data (bytes before base64), at most [`MAX_DATA_BYTES_LIMIT`].
    pub max_data_bytes: usize,
}

impl Default for ViewerOptions {
    fn default() -> Self {
        ViewerOptions {
            max_data_bytes: DEFAULT_MAX_DATA_BYTES,
        }
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct ViewerReport {
    /// The page.
    pub path: PathBuf,
    /// Frames in the trajectory.
    pub frames_total: usize,
    /// Frames in the page.
    pub frames_kept: usize,
    /// Every how many frames one was kept (1: all).
    pub kept_every: usize,
    /// Bytes of frame data (before base64).
    pub frame_bytes: usize,
    /// Bytes of the whole page.
    pub page_bytes: usize,
    /// Set when frames were left out: what was kept and how to keep more.
    pub note: Option<String>,
}

/// An error of the viewer; each names the folder or file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// The run folder does not exist or is not a folder.
    #[error("{path}: {} (give the output folder of `rapier-rods run`)", if *.exists { "not a folder" } else { "no such folder" })]
    NoFolder {
        /// The folder given.
        path: PathBuf,
        /// Whether something else (a file) is there.
        exists: bool,
    },
    /// A file the viewer needs is not in the folder.
    #[error("{path} is missing: {hint}")]
    Missing {
        /// The file.
        path: PathBuf,
        /// Where it comes from.
        hint: &'static str,
    },
    /// A file could not be read or does not hold what it should.
    #[error("{path}: {message}")]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line or field.
        message: String,
    },
    /// A [`ViewerInput`] built by hand that the loader would have refused.
    #[error("{0}")]
    Inconsistent(String),
    /// Not even the first and the last frame fit in the budget.
    #[error(
        "{rods} rods take {bytes_per_frame} bytes per frame: two frames exceed the viewer's \
         data limit of {limit} bytes (raise it with --max-mib)"
    )]
    TooLarge {
        /// Rods in the run.
        rods: usize,
        /// Bytes of one frame.
        bytes_per_frame: usize,
        /// The budget.
        limit: usize,
    },
    /// An option out of range.
    #[error("{0}")]
    Option(String),
    /// The page could not be written.
    #[error(transparent)]
    Output(#[from] OutputError),
}

const RUN_HINT: &str = "written by `rapier-rods run` (re-run the scene to get it)";

impl ViewerInput {
    /// Reads the run folder `dir`: `geometry.json`, `trajectory.csv`, and the title from
    /// `summary.json` (the folder's name if there is none).
    pub fn load(dir: &Path) -> Result<ViewerInput, ViewerError> {
        if !dir.is_dir() {
            return Err(ViewerError::NoFolder {
                path: dir.to_path_buf(),
                exists: dir.exists(),
            });
        }
        let geometry_path = dir.join("geometry.json");
        let text = read_existing(&geometry_path)?;
        let geometry: RunGeometry =
            serde_json::from_str(&text).map_err(|e| ViewerError::Malformed {
                path: geometry_path.clone(),
                message: e.to_string(),
            })?;
        geometry::check_geometry(&geometry).map_err(|message| ViewerError::Malformed {
            path: geometry_path.clone(),
            message,
        })?;

        let trajectory_path = dir.join("trajectory.csv");
        if !trajectory_path.is_file() {
            return Err(ViewerError::Missing {
                path: trajectory_path,
                hint: RUN_HINT,
            });
        }
        let mut frames =
            frames::read_trajectory(&trajectory_path, geometry.rods.len()).map_err(|message| {
                ViewerError::Malformed {
                    path: trajectory_path.clone(),
                    message,
                }
            })?;
        frames::add_empty_frames(&mut frames, &geometry.empty_samples, geometry.rods.len());
        let title = title_of(dir)?;
        Ok(ViewerInput {
            title,
            geometry,
            frames,
        })
    }
}

fn read_existing(path: &Path) -> Result<String, ViewerError> {
    if !path.is_file() {
        return Err(ViewerError::Missing {
            path: path.to_path_buf(),
            hint: RUN_HINT,
        });
    }
    std::fs::read_to_string(path).map_err(|e| ViewerError::Malformed {
        path: path.to_path_buf(),
        message: format!("cannot read it: {e}"),
    })
}

/// `scene (model)` from `summary.json`, else the folder's name. A `summary.json` that is not
/// JSON is an error; one without those fields (another version) just gives no title.
fn title_of(dir: &Path) -> Result<String, ViewerError> {
    let folder_name = || {
        dir.canonicalize()
            .ok()
            .and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "run".to_string())
    };
    let path = dir.join("summary.json");
    if !path.is_file() {
        return Ok(folder_name());
    }
    let text = read_existing(&path)?;
    let summary: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| ViewerError::Malformed {
            path: path.clone(),
            message: e.to_string(),
        })?;
    Ok(
        match (summary["scene"].as_str(), summary["model"].as_str()) {
            (Some(scene), Some(model)) => format!("{scene} ({model} contacts)"),
            (Some(scene), None) => scene.to_string(),
            _ => folder_name(),
        },
    )
}

/// Writes the page for `input` at `path`, whole (temporary name, then rename).
pub fn write_viewer(
    input: &ViewerInput,
    path: &Path,
    options: &ViewerOptions,
) -> Result<ViewerReport, ViewerError> {
    if !(1..=MAX_DATA_BYTES_LIMIT).contains(&options.max_data_bytes) {
        return Err(ViewerError::Option(format!(
            "the data limit {} bytes must lie between 1 byte and {} MiB",
            options.max_data_bytes,
            MAX_DATA_BYTES_LIMIT >> 20
        )));
    }
    check_input(input)?;
    let rods = input.geometry.rods.len();
    let encoded = data::encode(input, options.max_data_bytes)?;
    let page = html::page(&input.title, &encoded.json);
    write_atomic(path, |w| w.write_all(page.as_bytes()))?;
    let note = (encoded.kept_every > 1).then(|| {
        format!(
            "the frames of {} rods over {} samples exceed the viewer's limit of {:.0} MiB: \
             kept every {} frame and the last ({} frames, {:.1} MiB); raise --max-mib to keep more",
            rods,
            encoded.frames_total,
            options.max_data_bytes as f64 / f64::from(1 << 20),
            ordinal(encoded.kept_every),
            encoded.frames_kept,
            encoded.frame_bytes as f64 / f64::from(1 << 20),
        )
    });
    Ok(ViewerReport {
        path: path.to_path_buf(),
        frames_total: encoded.frames_total,
        frames_kept: encoded.frames_kept,
        kept_every: encoded.kept_every,
        frame_bytes: encoded.frame_bytes,
        page_bytes: page.len(),
        note,
    })
}

/// The checks [`ViewerInput::load`] makes, for an input built by hand: valid geometry, every
/// frame holding an entry for every rod (present or not), finite numbers, a rotation for
/// every rod present, times in order.
fn check_input(input: &ViewerInput) -> Result<(), ViewerError> {
    geometry::check_geometry(&input.geometry).map_err(ViewerError::Inconsistent)?;
    let rods = input.geometry.rods.len();
    if input.frames.is_empty() {
        return Err(ViewerError::Inconsistent(
            "no frames: nothing to replay".into(),
        ));
    }
    for (i, f) in input.frames.iter().enumerate() {
        if f.positions.len() != rods
            || f.quaternions.len() != rods
            || f.speeds.len() != rods
            || f.present.len() != rods
        {
            return Err(ViewerError::Inconsistent(format!(
                "frame {i} (t = {} s) does not hold the {rods} rods of the geometry",
                f.time
            )));
        }
        let finite = f.time.is_finite()
            && f.positions.iter().flatten().all(|v| v.is_finite())
            && f.quaternions.iter().flatten().all(|v| v.is_finite())
            && f.speeds.iter().all(|v| v.is_finite());
        if !finite {
            return Err(ViewerError::Inconsistent(format!(
                "frame {i} (t = {} s) holds a number that is not finite",
                f.time
            )));
        }
        // as the loader's: a present rod's quaternion is a rotation
        if let Some((r, norm)) = (0..rods)
            .filter(|&r| f.present[r])
            .find_map(|r| frames::not_a_rotation(&f.quaternions[r]).map(|n| (r, n)))
        {
            return Err(ViewerError::Inconsistent(format!(
                "frame {i} (t = {} s): rod {r}'s quaternion {:?} has length {norm}, not 1",
                f.time, f.quaternions[r]
            )));
        }
        if i > 0 && f.time <= input.frames[i - 1].time {
            return Err(ViewerError::Inconsistent(format!(
                "frame {i} (t = {} s) does not come after the one before it",
                f.time
            )));
        }
    }
    Ok(())
}

/// Reads the run folder `dir` and writes `dir/viewer.html`.
pub fn view(dir: &Path, options: &ViewerOptions) -> Result<ViewerReport, ViewerError> {
    let input = ViewerInput::load(dir)?;
    write_viewer(&input, &dir.join("viewer.html"), options)
}

fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (1, 11) | (2, 12) | (3, 13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}
