//! CI's check of a recorded uncovering GIF against the test's report (`uncover.json`): one
//! frame per iteration, each frame different from the one before, and the first showing the
//! cover on (drawn over most of the object, as the report's coverage after the first
//! iteration says); with `--verdict V`, the report's verdict is V (`success` or `stuck`).
//!
//! `cargo run --example check_video -- VIDEO.gif uncover.json [--verdict V] [--dump DIR]`
//! prints what it measured (and with `--dump` writes the frames as PNGs to look at), and exits
//! 1 when the video fails a check.

use std::process::ExitCode;

/// The view's background, as the recording's `ClearColor` sets it (sRGB bytes).
const BACKGROUND: [u8; 3] = [41, 43, 48];

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (Some(video), Some(report)) = (args.first(), args.get(1)) else {
        eprintln!("usage: check_video VIDEO.gif uncover.json [--verdict V] [--dump DIR]");
        return ExitCode::from(2);
    };
    let option = |name: &str| {
        let at = args.iter().position(|a| a == name)?;
        args.get(at + 1).map(String::as_str)
    };
    match check(video, report, option("--verdict"), option("--dump")) {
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

/// Every frame of the GIF, RGBA, with its size.
fn frames(path: &str) -> Result<(u16, u16, Vec<Vec<u8>>), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(file)
        .map_err(|e| format!("not a GIF: {e}"))?;
    let (width, height) = (decoder.width(), decoder.height());
    let mut all = Vec::new();
    while let Some(frame) = decoder
        .read_next_frame()
        .map_err(|e| format!("bad GIF: {e}"))?
    {
        if (frame.width, frame.height, frame.left, frame.top) != (width, height, 0, 0) {
            return Err("a frame does not cover the whole picture".into());
        }
        all.push(frame.buffer.to_vec());
    }
    Ok((width, height, all))
}

fn check(
    video: &str,
    report: &str,
    verdict: Option<&str>,
    dump: Option<&str>,
) -> Result<String, String> {
    let text = std::fs::read_to_string(report).map_err(|e| format!("{report}: {e}"))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{report}: {e}"))?;
    let reported = json["verdict"]
        .as_str()
        .ok_or("the report has no verdict")?;
    if let Some(expected) = verdict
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
    let (width, height, frames) = frames(video)?;
    if let Some(dir) = dump {
        std::fs::create_dir_all(dir).map_err(|e| format!("{dir}: {e}"))?;
        for (k, rgba) in frames.iter().enumerate() {
            let frame = coverwright::video::Frame {
                width: width as u32,
                height: height as u32,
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
    let same = frames.windows(2).filter(|w| w[0] == w[1]).count();
    if same > 0 {
        return Err(format!("{same} frames repeat the one before"));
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
        "{reported}: {} frames of {width}×{height} for {iterations} iterations, each different \
         from the last; the first {:.0}% drawn with {:.0}% of the coverage on",
        frames.len(),
        100.0 * first_drawn,
        100.0 * kept
    ))
}
