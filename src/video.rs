//! Videos of the uncovering test: frames (RGBA, taken at fixed simulation steps) written as an
//! animated GIF (pure Rust), an H.264 MP4 (through the `ffmpeg` program, where installed) or a
//! folder of numbered PNGs, chosen by the output path; and the overlay stamped on each frame
//! (iteration, covered count, verdict) in the pattern's stroke font, so a video says what it
//! shows without a window around it.

use crate::pattern::font;
use glam::DVec2;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

/// One frame: `width` × `height` pixels, RGBA, rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// 4 bytes a pixel.
    pub rgba: Vec<u8>,
}

/// What a video is written as, by its path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VideoFormat {
    /// `.mp4`: H.264 through ffmpeg.
    Mp4,
    /// `.gif`.
    Gif,
    /// No extension: a folder of `frame_00001.png`, ….
    Frames,
}

/// Why a video could not be written.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// The path's extension names no format this writes.
    #[error("{0}: cannot tell the video format (use .gif, .mp4, or a folder name for PNG frames)")]
    UnknownFormat(PathBuf),
    /// ffmpeg is not installed.
    #[error(
        "{0}: writing .mp4 needs the ffmpeg program, which is not installed here (write .gif or a folder of PNG frames instead)"
    )]
    NoFfmpeg(PathBuf),
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl VideoFormat {
    /// The format `path` names.
    pub fn of(path: &Path) -> Result<VideoFormat, VideoError> {
        match path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
        {
            None => Ok(VideoFormat::Frames),
            Some(e) if e == "gif" => Ok(VideoFormat::Gif),
            Some(e) if e == "mp4" => Ok(VideoFormat::Mp4),
            Some(_) => Err(VideoError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// How long a GIF shows its last frame (hundredths of a second).
const LAST_FRAME_CENTISECONDS: u16 = 250;

/// Where the frames go.
enum Sink {
    /// The encoder and the last frame, held back so that it can be shown longer.
    Gif(
        gif::Encoder<std::io::BufWriter<std::fs::File>>,
        Option<gif::Frame<'static>>,
    ),
    Mp4(Child),
    Frames,
}

/// A video being written: frames in order, then [`VideoWriter::finish`]. A GIF or MP4 is
/// written to a temporary file beside the output and renamed when finished, so a failed
/// recording never leaves half a video in its place.
pub struct VideoWriter {
    path: PathBuf,
    partial: PathBuf,
    size: (u32, u32),
    fps: u32,
    count: usize,
    sink: Sink,
}

impl VideoWriter {
    /// Starts a video of `width` × `height` frames at `fps` frames a second at `path`.
    pub fn create(path: &Path, width: u32, height: u32, fps: u32) -> Result<Self, VideoError> {
        let io = |e: std::io::Error| VideoError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let format = VideoFormat::of(path)?;
        let partial = match format {
            VideoFormat::Frames => path.to_path_buf(),
            _ => path.with_extension(format!(
                "partial.{}",
                path.extension().unwrap_or_default().to_string_lossy()
            )),
        };
        let sink = match format {
            VideoFormat::Frames => {
                std::fs::create_dir_all(path).map_err(io)?;
                Sink::Frames
            }
            VideoFormat::Gif => {
                let file = std::io::BufWriter::new(std::fs::File::create(&partial).map_err(io)?);
                let (w, h) = (to_u16(width, path)?, to_u16(height, path)?);
                let mut encoder =
                    gif::Encoder::new(file, w, h, &[]).map_err(|e| VideoError::Io {
                        path: path.to_path_buf(),
                        message: e.to_string(),
                    })?;
                encoder
                    .set_repeat(gif::Repeat::Infinite)
                    .map_err(|e| VideoError::Io {
                        path: path.to_path_buf(),
                        message: e.to_string(),
                    })?;
                Sink::Gif(encoder, None)
            }
            VideoFormat::Mp4 => {
                let size = format!("{width}x{height}");
                let child = Command::new("ffmpeg")
                    .args([
                        "-y",
                        "-loglevel",
                        "error",
                        "-f",
                        "rawvideo",
                        "-pix_fmt",
                        "rgba",
                    ])
                    .args(["-s", &size, "-r", &fps.to_string(), "-i", "-"])
                    // H.264 in 4:2:0 wants even sides: an odd one loses its last pixel.
                    .args(["-vf", "crop=trunc(iw/2)*2:trunc(ih/2)*2"])
                    .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-f", "mp4"])
                    .arg(&partial)
                    .stdin(Stdio::piped())
                    .spawn();
                match child {
                    Ok(child) => Sink::Mp4(child),
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                        return Err(VideoError::NoFfmpeg(path.to_path_buf()));
                    }
                    Err(e) => return Err(io(e)),
                }
            }
        };
        Ok(VideoWriter {
            path: path.to_path_buf(),
            partial,
            size: (width, height),
            fps: fps.max(1),
            count: 0,
            sink,
        })
    }

    /// Appends `frame` (of the video's size).
    pub fn push(&mut self, frame: &Frame) -> Result<(), VideoError> {
        let path = self.path.clone();
        let fail = |message: String| VideoError::Io {
            path: path.clone(),
            message,
        };
        if (frame.width, frame.height) != self.size {
            return Err(fail(format!(
                "frame {} is {}×{}, not {}×{}",
                self.count + 1,
                frame.width,
                frame.height,
                self.size.0,
                self.size.1
            )));
        }
        self.count += 1;
        match &mut self.sink {
            Sink::Gif(encoder, held) => {
                let (w, h) = (frame.width as u16, frame.height as u16);
                let mut rgba = frame.rgba.clone();
                let mut gif_frame = gif::Frame::from_rgba_speed(w, h, &mut rgba, 10);
                gif_frame.delay = (100 / self.fps).max(1) as u16;
                match held.replace(gif_frame) {
                    Some(previous) => encoder
                        .write_frame(&previous)
                        .map_err(|e| fail(e.to_string())),
                    None => Ok(()),
                }
            }
            Sink::Mp4(child) => child
                .stdin
                .as_mut()
                .ok_or_else(|| fail("ffmpeg closed its input".into()))?
                .write_all(&frame.rgba)
                .map_err(|e| fail(format!("ffmpeg stopped: {e}"))),
            Sink::Frames => {
                let file = self.path.join(format!("frame_{:05}.png", self.count));
                write_png(&file, frame).map_err(|message| VideoError::Io {
                    path: file,
                    message,
                })
            }
        }
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.count
    }

    /// Finishes the video and puts it in place.
    pub fn finish(self) -> Result<PathBuf, VideoError> {
        let fail = |message: String| VideoError::Io {
            path: self.path.clone(),
            message,
        };
        match self.sink {
            Sink::Frames => return Ok(self.path),
            Sink::Gif(mut encoder, held) => {
                if let Some(mut last) = held {
                    // The verdict's frame stays up before the GIF loops.
                    last.delay = LAST_FRAME_CENTISECONDS;
                    encoder
                        .write_frame(&last)
                        .map_err(|e| fail(e.to_string()))?;
                }
                let mut file = encoder.into_inner().map_err(|e| fail(e.to_string()))?;
                file.flush().map_err(|e| fail(e.to_string()))?;
            }
            Sink::Mp4(mut child) => {
                drop(child.stdin.take());
                let status = child.wait().map_err(|e| fail(e.to_string()))?;
                if !status.success() {
                    return Err(fail(format!("ffmpeg failed ({status})")));
                }
            }
        }
        std::fs::rename(&self.partial, &self.path).map_err(|e| fail(e.to_string()))?;
        Ok(self.path)
    }
}

fn to_u16(n: u32, path: &Path) -> Result<u16, VideoError> {
    u16::try_from(n).map_err(|_| VideoError::Io {
        path: path.to_path_buf(),
        message: format!("{n} pixels is too large for a GIF"),
    })
}

/// Writes `frame` as a PNG file.
pub fn write_png(path: &Path, frame: &Frame) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| e.to_string())?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), frame.width, frame.height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer
        .write_image_data(&frame.rgba)
        .map_err(|e| e.to_string())
}

impl Frame {
    /// Stamps `lines` of text (the stroke font's characters; others are left out) in the
    /// top-left corner, `height` pixels tall, in `colour` over a dark band.
    pub fn stamp(&mut self, lines: &[String], height: u32, colour: [u8; 3]) {
        let h = height as f64;
        let band = (lines.len() as f64 * 1.8 * h + h) as u32;
        for y in 0..band.min(self.height) {
            for x in 0..self.width {
                let i = 4 * (y * self.width + x) as usize;
                self.rgba[i..i + 3]
                    .iter_mut()
                    .for_each(|c| *c = (*c as u32 / 3) as u8);
            }
        }
        for (row, line) in lines.iter().enumerate() {
            let text: String = line
                .chars()
                .filter(|&c| font::can_draw(&c.to_string()))
                .collect();
            let width = text.chars().count() as f64 * 5.0 * h / 6.0;
            let centre = DVec2::new(0.5 * h + 0.5 * width, (row as f64 * 1.8 + 1.0) * h);
            for stroke in font::strokes(&text, DVec2::ZERO, h) {
                for pair in stroke.windows(2) {
                    // The font's y is up; the frame's rows go down.
                    let flip = |p: DVec2| DVec2::new(centre.x + p.x, centre.y - p.y);
                    self.line(flip(pair[0]), flip(pair[1]), (h / 8.0).max(1.0), colour);
                }
            }
        }
    }

    /// The part `[x, y, width, height]` of the frame (clamped to it).
    pub fn crop(&self, [x, y, width, height]: [u32; 4]) -> Frame {
        let x = x.min(self.width);
        let y = y.min(self.height);
        let width = width.min(self.width - x);
        let height = height.min(self.height - y);
        let mut rgba = Vec::with_capacity((4 * width * height) as usize);
        for row in y..y + height {
            let start = 4 * (row * self.width + x) as usize;
            rgba.extend_from_slice(&self.rgba[start..start + 4 * width as usize]);
        }
        Frame {
            width,
            height,
            rgba,
        }
    }

    /// A line `thickness` pixels wide from `a` to `b` (pixels).
    fn line(&mut self, a: DVec2, b: DVec2, thickness: f64, colour: [u8; 3]) {
        let steps = (a.distance(b).ceil() as usize).max(1) * 2;
        let r = (0.5 * thickness).ceil() as i64;
        for k in 0..=steps {
            let p = a.lerp(b, k as f64 / steps as f64);
            for dy in -r..=r {
                for dx in -r..=r {
                    let (x, y) = (p.x.round() as i64 + dx, p.y.round() as i64 + dy);
                    if x >= 0 && y >= 0 && (x as u32) < self.width && (y as u32) < self.height {
                        let i = 4 * (y as usize * self.width as usize + x as usize);
                        self.rgba[i..i + 3].copy_from_slice(&colour);
                    }
                }
            }
        }
    }
}
