//! Animations: rendered frames streamed into a GIF (the `gif` crate, a NeuQuant palette per
//! frame) or, through the `ffmpeg` program, an MP4 (H.264) or WebM (VP9). Frames are written as
//! they come, never held together, and the file is written under a temporary name beside the
//! destination and renamed only once complete, so a failed or interrupted render leaves no
//! half-written video.

use super::RenderError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};

/// Why a video could not be written.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// A frame rate out of range.
    #[error("--fps: expected frames per second in (0, 120], got {0}")]
    Fps(f64),
    /// Something wrong with the video file (its name, its folder, the encoder, the disk).
    #[error("{}: {problem}", path.display())]
    File {
        /// The video (never its temporary name).
        path: PathBuf,
        /// What went wrong.
        problem: VideoProblem,
    },
    /// The finished video could not be put in place.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
}

/// What went wrong with a video file.
#[derive(Debug, thiserror::Error)]
pub enum VideoProblem {
    /// Not a `.gif`, `.mp4` or `.webm`.
    #[error("expected a .gif, .mp4 or .webm file name")]
    Extension,
    /// A path with no file name (or not UTF-8).
    #[error("not a file name")]
    NotAFileName,
    /// The folder it goes into is not there.
    #[error("its folder {} does not exist", .0.display())]
    NoFolder(PathBuf),
    /// A GIF side over 65535 pixels.
    #[error("GIF is at most 65535 {0}")]
    GifTooLarge(&'static str),
    /// Writing the file.
    #[error("{0}")]
    Io(std::io::Error),
    /// The GIF encoder failed.
    #[error("{0}")]
    Gif(gif::EncodingError),
    /// ffmpeg is not installed.
    #[error("{FFMPEG_HINT}")]
    NoFfmpeg,
    /// ffmpeg could not be started.
    #[error("starting ffmpeg: {0}")]
    StartFfmpeg(std::io::Error),
    /// ffmpeg exited with an error (its own message says why).
    #[error("ffmpeg failed ({status}): {stderr}")]
    Ffmpeg {
        /// Its exit status.
        status: ExitStatus,
        /// What it wrote on stderr, trimmed.
        stderr: String,
    },
    /// A frame of the wrong size.
    #[error("a frame of {got} bytes, expected {want}")]
    FrameSize {
        /// Bytes given.
        got: usize,
        /// Bytes of a frame of the video's size.
        want: usize,
    },
    /// ffmpeg's input pipe is gone.
    #[error("ffmpeg's input is closed")]
    InputClosed,
    /// A frame after the video was finished.
    #[error("the video is already finished")]
    Finished,
    /// A video of no frames.
    #[error("no frames to write")]
    NoFrames,
}

/// A video container, from the file's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// `.gif`, encoded here.
    Gif,
    /// `.mp4` (H.264), through ffmpeg.
    Mp4,
    /// `.webm` (VP9), through ffmpeg.
    Webm,
}

impl VideoFormat {
    /// The format of `path` by its extension.
    pub fn of(path: &Path) -> Result<VideoFormat, RenderError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gif") => Ok(VideoFormat::Gif),
            Some("mp4") => Ok(VideoFormat::Mp4),
            Some("webm") => Ok(VideoFormat::Webm),
            _ => Err(video_err(path, VideoProblem::Extension)),
        }
    }
}

/// NeuQuant's sampling for the GIF palettes: 1 samples every pixel (best colours, slowest), 30
/// the fewest.
const GIF_SPEED: i32 = 10;

/// A frame's 256-colour palette and its pixels' indices: NeuQuant's palette for the frame (fewer
/// entries by `keys`), plus `keys` themselves, the palette's exact colours, so that small marks
/// drawn in them (a legend swatch, a target, a selfish UAV's label) keep their colour; each pixel
/// takes the nearer of NeuQuant's entry and the nearest key.
fn quantise(rgba: &[u8], keys: &[[u8; 3]]) -> (Vec<u8>, Vec<u8>) {
    let nq = color_quant::NeuQuant::new(GIF_SPEED, 256 - keys.len(), rgba);
    let mut palette = nq.color_map_rgb();
    let base = palette.len() / 3;
    palette.extend(keys.iter().flatten());
    let d2 =
        |a: &[u8], b: &[u8]| -> i32 { (0..3).map(|c| (a[c] as i32 - b[c] as i32).pow(2)).sum() };
    let indices = rgba
        .chunks_exact(4)
        .map(|px| {
            let i = nq.index_of(px);
            let mut best = (d2(&palette[3 * i..3 * i + 3], px), i);
            for (k, key) in keys.iter().enumerate() {
                let d = d2(key, px);
                if d < best.0 {
                    best = (d, base + k);
                }
            }
            best.1 as u8
        })
        .collect();
    (palette, indices)
}

/// What ffmpeg says when it is not installed, and how to get it.
pub const FFMPEG_HINT: &str = "MP4 and WebM are written by the ffmpeg program, which is not \
     installed (or not on PATH): `apt-get install -y ffmpeg` (Debian/Ubuntu), or write a .gif, \
     which covey encodes itself";

enum Sink {
    Gif(Box<gif::Encoder<BufWriter<File>>>),
    Ffmpeg {
        child: Child,
        stdin: Option<ChildStdin>,
    },
}

/// A video being written, one frame at a time.
pub struct VideoWriter {
    /// Colours every GIF palette holds exactly.
    keys: Vec<[u8; 3]>,
    path: PathBuf,
    tmp: PathBuf,
    size: [u32; 2],
    fps: f64,
    frames: usize,
    sink: Option<Sink>,
}

fn video_err(path: &Path, problem: VideoProblem) -> RenderError {
    RenderError::Video(VideoError::File {
        path: path.to_path_buf(),
        problem,
    })
}

/// ffmpeg's failure from its finished output.
fn ffmpeg_failed(out: &std::process::Output) -> VideoProblem {
    VideoProblem::Ffmpeg {
        status: out.status,
        stderr: String::from_utf8_lossy(&out.stderr).trim().to_string(),
    }
}

impl VideoWriter {
    /// Starts `path` (its format from the extension) for frames of `size` at `fps`.
    pub fn create(path: &Path, size: [u32; 2], fps: f64) -> Result<VideoWriter, RenderError> {
        let format = VideoFormat::of(path)?;
        if !(fps.is_finite() && fps > 0.0 && fps <= 120.0) {
            return Err(RenderError::Video(VideoError::Fps(fps)));
        }
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| video_err(path, VideoProblem::NotAFileName))?;
        let folder = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if !folder.is_dir() {
            return Err(video_err(
                path,
                VideoProblem::NoFolder(folder.to_path_buf()),
            ));
        }
        remove_stale_partials(folder, name);
        let tmp = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
        let sink = match format {
            VideoFormat::Gif => {
                let (w, h) = (
                    u16::try_from(size[0])
                        .map_err(|_| video_err(path, VideoProblem::GifTooLarge("wide")))?,
                    u16::try_from(size[1])
                        .map_err(|_| video_err(path, VideoProblem::GifTooLarge("high")))?,
                );
                let gif = |e| video_err(path, VideoProblem::Gif(e));
                let file = File::create(&tmp).map_err(|e| video_err(path, VideoProblem::Io(e)))?;
                let mut enc = gif::Encoder::new(BufWriter::new(file), w, h, &[]).map_err(gif)?;
                enc.set_repeat(gif::Repeat::Infinite).map_err(gif)?;
                Sink::Gif(Box::new(enc))
            }
            VideoFormat::Mp4 | VideoFormat::Webm => {
                let codec: &[&str] = if format == VideoFormat::Mp4 {
                    &[
                        "-c:v",
                        "libx264",
                        "-pix_fmt",
                        "yuv420p",
                        "-movflags",
                        "+faststart",
                        "-f",
                        "mp4",
                    ]
                } else {
                    &[
                        "-c:v",
                        "libvpx-vp9",
                        "-b:v",
                        "0",
                        "-crf",
                        "32",
                        "-pix_fmt",
                        "yuv420p",
                        "-f",
                        "webm",
                    ]
                };
                let mut child = Command::new("ffmpeg")
                    .args([
                        "-y",
                        "-loglevel",
                        "error",
                        "-f",
                        "rawvideo",
                        "-pix_fmt",
                        "rgba",
                    ])
                    .args(["-s", &format!("{}x{}", size[0], size[1])])
                    .args(["-r", &format!("{fps}"), "-i", "-"])
                    .args(codec)
                    .arg(&tmp)
                    .stdin(Stdio::piped())
                    .stdout(Stdio::null())
                    .stderr(Stdio::piped())
                    .spawn()
                    .map_err(|e| match e.kind() {
                        std::io::ErrorKind::NotFound => video_err(path, VideoProblem::NoFfmpeg),
                        _ => video_err(path, VideoProblem::StartFfmpeg(e)),
                    })?;
                let stdin = child.stdin.take();
                Sink::Ffmpeg { child, stdin }
            }
        };
        Ok(VideoWriter {
            keys: super::palette::keys(),
            path: path.to_path_buf(),
            tmp,
            size,
            fps,
            frames: 0,
            sink: Some(sink),
        })
    }

    /// Appends one frame of RGBA8 pixels (`size` as created).
    pub fn push(&mut self, rgba: &[u8]) -> Result<(), RenderError> {
        let want = self.size[0] as usize * self.size[1] as usize * 4;
        if rgba.len() != want {
            return Err(video_err(
                &self.path,
                VideoProblem::FrameSize {
                    got: rgba.len(),
                    want,
                },
            ));
        }
        let delay_cs = (100.0 / self.fps).round().clamp(1.0, 65535.0) as u16;
        match self.sink.as_mut() {
            Some(Sink::Gif(enc)) => {
                let (palette, indices) = quantise(rgba, &self.keys);
                let mut frame = gif::Frame::from_palette_pixels(
                    self.size[0] as u16,
                    self.size[1] as u16,
                    indices,
                    palette,
                    None,
                );
                frame.delay = delay_cs;
                enc.write_frame(&frame)
                    .map_err(|e| video_err(&self.path, VideoProblem::Gif(e)))?;
            }
            Some(Sink::Ffmpeg { stdin, .. }) => {
                let pipe = stdin
                    .as_mut()
                    .ok_or_else(|| video_err(&self.path, VideoProblem::InputClosed))?;
                if let Err(e) = pipe.write_all(rgba) {
                    // ffmpeg exited early: its own message says why.
                    let why = match self.sink.take() {
                        Some(Sink::Ffmpeg { child, stdin }) => {
                            drop(stdin);
                            match child.wait_with_output() {
                                Ok(out) => ffmpeg_failed(&out),
                                Err(_) => VideoProblem::Io(e),
                            }
                        }
                        _ => VideoProblem::Io(e),
                    };
                    return Err(video_err(&self.path, why));
                }
            }
            None => return Err(video_err(&self.path, VideoProblem::Finished)),
        }
        self.frames += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Completes the file and puts it in place; returns the number of frames.
    pub fn finish(mut self) -> Result<usize, RenderError> {
        if self.frames == 0 {
            return Err(video_err(&self.path, VideoProblem::NoFrames));
        }
        match self.sink.take() {
            Some(Sink::Gif(enc)) => {
                let io = |e| video_err(&self.path, VideoProblem::Io(e));
                let w = enc
                    .into_inner()
                    .map_err(|e| video_err(&self.path, VideoProblem::Gif(e)))?;
                w.into_inner()
                    .map_err(|e| io(e.into_error()))?
                    .sync_all()
                    .map_err(io)?;
            }
            Some(Sink::Ffmpeg { child, stdin }) => {
                drop(stdin);
                let out = child
                    .wait_with_output()
                    .map_err(|e| video_err(&self.path, VideoProblem::Io(e)))?;
                if !out.status.success() {
                    return Err(video_err(&self.path, ffmpeg_failed(&out)));
                }
            }
            None => return Err(video_err(&self.path, VideoProblem::Finished)),
        }
        crate::io::finish_partial(&self.tmp, &self.path).map_err(VideoError::from)?;
        Ok(self.frames)
    }
}

/// Removes the `.NAME.partial-PID` files in `folder` that a killed render of `name` left (its
/// process no longer running; where `/proc` is not there to ask, every one): a render stopped
/// by SIGKILL or a power cut cannot remove its own.
fn remove_stale_partials(folder: &Path, name: &str) {
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = std::fs::read_dir(folder) else {
        return;
    };
    let proc = Path::new("/proc");
    for e in entries.flatten() {
        let file = e.file_name();
        let Some(pid) = file.to_str().and_then(|f| f.strip_prefix(&prefix)) else {
            continue;
        };
        let alive = pid.parse::<u32>().is_ok_and(|p| {
            p == std::process::id() || (proc.is_dir() && proc.join(p.to_string()).exists())
        });
        if !alive {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        // Not finished (an error, an interrupt): stop ffmpeg and remove the partial file. After
        // `finish` the temporary name no longer exists.
        if let Some(Sink::Ffmpeg { mut child, stdin }) = self.sink.take() {
            drop(stdin);
            let _ = child.kill();
            let _ = child.wait();
        }
        let _ = std::fs::remove_file(&self.tmp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_killed_renders_partial_is_removed_and_a_live_ones_kept() {
        // Issue 44: a render ended by SIGKILL or SIGHUP left `.x.gif.partial-PID` for ever.
        let dir = tempfile::tempdir().unwrap();
        let dead = dir.path().join(".x.gif.partial-4294967295");
        let live = dir
            .path()
            .join(format!(".x.gif.partial-{}", std::process::id()));
        let other = dir.path().join(".y.gif.partial-4294967295");
        for f in [&dead, &live, &other] {
            std::fs::write(f, b"part").unwrap();
        }
        remove_stale_partials(dir.path(), "x.gif");
        assert!(!dead.exists(), "a dead process's partial is removed");
        assert!(live.exists(), "this process's own is kept");
        assert!(other.exists(), "another name's is not touched");
    }

    #[test]
    fn a_video_in_a_missing_folder_names_the_video_not_its_partial() {
        let e = VideoWriter::create(Path::new("no-such-folder/x.gif"), [16, 16], 10.0)
            .err()
            .expect("refused");
        let m = e.to_string();
        assert!(
            m.contains("no-such-folder/x.gif") && !m.contains("partial"),
            "{m}"
        );
        assert!(m.contains("does not exist"), "{m}");
    }
}
