//! CI's check of a recorded uncovering video (GIF, or MP4 read through ffmpeg) against the
//! test's report (`uncover.json`): one frame per iteration, each frame's picture (below the
//! caption) different from the one before and a good part of it changed from the first to the
//! last (the cover coming off), and the first showing the cover on (drawn over most of the object, as the report's
//! coverage after the first iteration says); with `--verdict V`, the report's verdict is V
//! (`success` or `stuck`); with `--size WxH` and `--fps F`, the video's frame size and rate.
//!
//! `cargo run --example check_video -- VIDEO uncover.json [--verdict V] [--size WxH] [--fps F]
//! [--dump DIR]` prints what it measured (and with `--dump` writes the frames as PNGs to look
//! at), and exits 1 when the video fails a check.

use std::process::{Command, ExitCode};

/// The view's background, as the recording's `ClearColor` sets it (sRGB bytes).
const BACKGROUND: [u8; 3] = [41, 43, 48];
/// The caption is stamped over the top this share of each frame (two lines at a 24th of the
/// height, `Frame::stamp`).
const CAPTION_BAND: f64 = 0.2;
/// The least share of the picture below the caption that changes from the first frame to the
/// last: the cover coming off the object.
const MIN_CHANGE: f64 = 0.02;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(video), Some(report)) = (args.first(), args.get(1)) else {
        eprintln!(
            "usage: check_video VIDEO uncover.json [--verdict V] [--size WxH] [--fps F] [--dump DIR]"
        );
        return ExitCode::from(2);
    };
    let option = |name: &str| {
        let at = args.iter().position(|a| a == name)?;
        args.get(at + 1).map(String::as_str)
    };
    let wanted = Wanted {
        verdict: option("--verdict"),
        size: option("--size"),
        fps: option("--fps"),
    };
    match check(video, report, &wanted, option("--dump")) {
        Ok(summary) => {
            println!("{video}: {summary}");
            ExitCode::SUCCESS
        }
        Err(problem) => {
            eprintln!("{video}: {problem}");
            ExitCode::FAILURE
        }
    }
}

/// What the command line asks of the video besides the report's own checks.
struct Wanted<'a> {
    verdict: Option<&'a str>,
    size: Option<&'a str>,
    fps: Option<&'a str>,
}

/// A decoded video: its frames as RGBA, its size and its frame rate.
struct Video {
    width: u32,
    height: u32,
    fps: f64,
    frames: Vec<Vec<u8>>,
}

/// Every frame of the GIF; its rate from the first frame's delay (the last one is held).
fn read_gif(path: &str) -> Result<Video, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(file)
        .map_err(|e| format!("not a GIF: {e}"))?;
    let (width, height) = (decoder.width(), decoder.height());
    let (mut frames, mut delay) = (Vec::new(), None);
    while let Some(frame) = decoder
        .read_next_frame()
        .map_err(|e| format!("bad GIF: {e}"))?
    {
        if (frame.width, frame.height, frame.left, frame.top) != (width, height, 0, 0) {
            return Err("a frame does not cover the whole picture".into());
        }
        delay.get_or_insert(frame.delay);
        frames.push(frame.buffer.to_vec());
    }
    Ok(Video {
        width: width.into(),
        height: height.into(),
        fps: 100.0 / delay.unwrap_or(0).max(1) as f64,
        frames,
    })
}

/// Every frame of the MP4, decoded by ffmpeg; its size and rate as ffprobe reads them.
fn read_mp4(path: &str) -> Result<Video, String> {
    let run = |program: &str, args: &[&str]| -> Result<Vec<u8>, String> {
        let out = Command::new(program)
            .args(args)
            .output()
            .map_err(|e| format!("cannot run {program}: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "{program}: {}",
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        Ok(out.stdout)
    };
    let entries = "stream=width,height,r_frame_rate";
    let probe = run(
        "ffprobe",
        &[
            "-v",
            "error",
            "-select_streams",
            "v:0",
            "-show_entries",
            entries,
            "-of",
            "csv=p=0",
            path,
        ],
    )?;
    let probe = String::from_utf8_lossy(&probe);
    let fields: Vec<&str> = probe.trim().split(',').collect();
    let [width, height, rate] = fields[..] else {
        return Err(format!("ffprobe says {probe:?}"));
    };
    let number = |s: &str| {
        s.parse::<f64>()
            .map_err(|_| format!("ffprobe says {probe:?}"))
    };
    let (width, height) = (number(width)? as u32, number(height)? as u32);
    let fps = match rate.split_once('/') {
        Some((n, d)) => number(n)? / number(d)?.max(1.0),
        None => number(rate)?,
    };
    let raw = run(
        "ffmpeg",
        &[
            "-v", "error", "-i", path, "-f", "rawvideo", "-pix_fmt", "rgba", "-",
        ],
    )?;
    let frame_bytes = (4 * width * height).max(1) as usize;
    Ok(Video {
        width,
        height,
        fps,
        frames: raw.chunks(frame_bytes).map(<[u8]>::to_vec).collect(),
    })
}

fn check(video: &str, report: &str, wanted: &Wanted, dump: Option<&str>) -> Result<String, String> {
    let text = std::fs::read_to_string(report).map_err(|e| format!("{report}: {e}"))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{report}: {e}"))?;
    let reported = json["verdict"]
        .as_str()
        .ok_or("the report has no verdict")?;
    if let Some(expected) = wanted.verdict
        && reported != expected
    {
        return Err(format!("{report} says {reported}, not {expected}"));
    }
    let iterations = json["iterations"]
        .as_u64()
        .ok_or("the report has no iterations")? as usize;
    let covered: Vec<u64> = json["covered_history"]
        .as_array()
        .ok_or("the report has no covered_history")?
        .iter()
        .filter_map(|c| c.as_u64())
        .collect();
    let Video {
        width,
        height,
        fps,
        frames,
    } = if video.ends_with(".mp4") {
        read_mp4(video)?
    } else {
        read_gif(video)?
    };
    if let Some(size) = wanted.size
        && size != format!("{width}x{height}")
    {
        return Err(format!("{width}x{height} frames, not {size}"));
    }
    if let Some(rate) = wanted.fps {
        let rate: f64 = rate
            .parse()
            .map_err(|_| format!("--fps {rate}: not a number"))?;
        if (fps - rate).abs() > 0.01 * rate {
            return Err(format!("{fps:.2} frames a second, not {rate}"));
        }
    }
    if let Some(dir) = dump {
        std::fs::create_dir_all(dir).map_err(|e| format!("{dir}: {e}"))?;
        for (k, rgba) in frames.iter().enumerate() {
            let frame = coverwright::video::Frame {
                width,
                height,
                rgba: rgba.clone(),
            };
            coverwright::video::write_png(
                &std::path::Path::new(dir).join(format!("{:05}.png", k + 1)),
                &frame,
            )?;
        }
    }
    if frames.len() != iterations {
        return Err(format!(
            "{} frames for {iterations} iterations",
            frames.len()
        ));
    }
    // Below the caption band (which differs on every frame, as it counts the iterations):
    // the picture itself moves from each frame to the next, and the cover, coming off,
    // changes a good part of it between the first frame and the last.
    let below = (CAPTION_BAND * height as f64) as usize * width as usize * 4;
    let changed = |a: &[u8], b: &[u8]| {
        let (a, b) = (&a[below.min(a.len())..], &b[below.min(b.len())..]);
        let differs = |(p, q): (&[u8], &[u8])| {
            (0..3)
                .map(|c| (p[c] as i32 - q[c] as i32).abs())
                .sum::<i32>()
                > 30
        };
        a.chunks(4)
            .zip(b.chunks(4))
            .filter(|&pq| differs(pq))
            .count() as f64
            / (a.len() / 4).max(1) as f64
    };
    let same = frames
        .windows(2)
        .filter(|w| changed(&w[0], &w[1]) == 0.0)
        .count();
    if same > 0 {
        return Err(format!(
            "{same} frames repeat the picture of the one before"
        ));
    }
    let came_off = changed(&frames[0], &frames[frames.len() - 1]);
    if came_off < MIN_CHANGE {
        return Err(format!(
            "the first and the last frame differ in only {:.1}% of the picture",
            100.0 * came_off
        ));
    }
    let drawn = |rgba: &[u8]| {
        let differs = |p: &[u8]| {
            (0..3)
                .map(|c| (p[c] as i32 - BACKGROUND[c] as i32).abs())
                .sum::<i32>()
                > 60
        };
        rgba.chunks(4).filter(|p| differs(p)).count() as f64 / (rgba.len() / 4).max(1) as f64
    };
    let first_drawn = drawn(&frames[0]);
    let kept = covered
        .get(1)
        .zip(covered.first())
        .map_or(0.0, |(&a, &b)| a as f64 / b.max(1) as f64);
    if first_drawn < 0.05 || kept < 0.9 {
        return Err(format!(
            "the first frame does not show the cover on: {:.0}% drawn, {:.0}% of the cover's coverage left",
            100.0 * first_drawn,
            100.0 * kept
        ));
    }
    Ok(format!(
        "{reported}: {} frames of {width}×{height} at {fps:.1} a second for {iterations} \
         iterations, each picture different from the last and {:.0}% of it changed from the \
         first to the last; the first {:.0}% drawn with {:.0}% of the coverage on",
        frames.len(),
        100.0 * came_off,
        100.0 * first_drawn,
        100.0 * kept
    ))
}
