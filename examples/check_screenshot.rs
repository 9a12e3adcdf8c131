//! CI's check that a screenshot of the window shows what it should: the panel and the 3D view
//! are both there and differ, the view shows something besides its background (the cover),
//! with `--verdict success|stuck|held` the uncovering verdict (or a pull by hand's: out, in
//! the success colour, or held back) is written over the top of the view in its colour (and
//! the others' are not), and with `--opening` an opening is drawn in the view in its pink (the
//! advisor's suggestion under the pointer, say).
//!
//! `cargo run --example check_screenshot -- SHOT.png [--verdict V] [--opening]` prints what
//! it measured and exits 1 when the screenshot fails a check.

use std::process::ExitCode;

/// The side panel is at least this wide (pixels) in a 1280-pixel window.
const PANEL: u32 = 250;
/// The view's background, as `ClearColor` sets it (sRGB bytes).
const BACKGROUND: [u8; 3] = [41, 43, 48];
/// The colours of the verdict over the view (`status_overlay` in `src/ui/opening.rs`, and
/// `hand_overlay` in `src/ui/hand.rs` for a pull by hand): success (or out by hand), stuck,
/// held back by hand.
const VERDICT_COLOURS: [(&str, [u8; 3]); 3] = [
    ("success", [110, 220, 120]),
    ("stuck", [255, 110, 100]),
    ("held", [255, 170, 80]),
];
/// The opening's colour in the view (`OPENING_COLOUR` in `src/ui/opening.rs`).
const OPENING: [u8; 3] = [255, 51, 115];
/// The verdict is written in the top this share of the view.
const VERDICT_BAND: f64 = 0.15;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: check_screenshot SHOT.png [--verdict success|stuck|held] [--opening]");
        return ExitCode::from(2);
    };
    let verdict = args
        .iter()
        .position(|a| a == "--verdict")
        .and_then(|i| args.get(i + 1));
    let opening = args.iter().any(|a| a == "--opening");
    match check(path, verdict.map(String::as_str), opening) {
        Ok(summary) => {
            println!("{path}: {summary}");
            ExitCode::SUCCESS
        }
        Err(problem) => {
            eprintln!("{path}: {problem}");
            ExitCode::FAILURE
        }
    }
}

/// An RGB image.
struct Shot {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

impl Shot {
    fn read(path: &str) -> Result<Shot, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
        let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
        decoder.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = decoder.read_info().map_err(|e| format!("not a PNG: {e}"))?;
        let mut bytes = vec![0; reader.output_buffer_size().ok_or("too large")?];
        let info = reader
            .next_frame(&mut bytes)
            .map_err(|e| format!("bad PNG: {e}"))?;
        let channels = info.color_type.samples();
        let rgb = bytes[..info.buffer_size()]
            .chunks(channels)
            .map(|p| match channels {
                1 | 2 => [p[0]; 3],
                _ => [p[0], p[1], p[2]],
            })
            .collect();
        Ok(Shot {
            width: info.width,
            height: info.height,
            rgb,
        })
    }

    /// The pixels with `x` in `range`.
    fn columns(&self, range: std::ops::Range<u32>) -> impl Iterator<Item = [u8; 3]> + '_ {
        (0..self.height).flat_map(move |y| {
            range
                .clone()
                .map(move |x| self.rgb[(y * self.width + x) as usize])
        })
    }
}

/// Distinct colours at 5 bits a channel.
fn distinct(pixels: impl Iterator<Item = [u8; 3]>) -> usize {
    let mut seen = std::collections::HashSet::new();
    pixels.for_each(|[r, g, b]| {
        seen.insert((r >> 3, g >> 3, b >> 3));
    });
    seen.len()
}

/// The mean colour.
fn mean(pixels: impl Iterator<Item = [u8; 3]>) -> [f64; 3] {
    let (mut sum, mut n) = ([0.0; 3], 0.0f64);
    for p in pixels {
        (0..3).for_each(|c| sum[c] += p[c] as f64);
        n += 1.0;
    }
    sum.map(|s| s / n.max(1.0))
}

/// Pixels of the view's top band within a few levels of `colour` in every channel.
fn in_colour(shot: &Shot, view: std::ops::Range<u32>, colour: [u8; 3]) -> usize {
    let band = (VERDICT_BAND * shot.height as f64) as u32;
    let near = |p: [u8; 3]| (0..3).all(|c| (p[c] as i32 - colour[c] as i32).abs() <= 12);
    (0..band)
        .flat_map(|y| view.clone().map(move |x| (x, y)))
        .filter(|&(x, y)| near(shot.rgb[(y * shot.width + x) as usize]))
        .count()
}

/// That the verdict `expected` is written over the view and the other is not.
fn check_verdict(
    shot: &Shot,
    view: std::ops::Range<u32>,
    expected: &str,
) -> Result<String, String> {
    let (mut shown, mut other) = (0, 0);
    for (name, colour) in VERDICT_COLOURS {
        let n = in_colour(shot, view.clone(), colour);
        if name == expected {
            shown = n;
        } else {
            other = other.max(n);
        }
    }
    if !VERDICT_COLOURS.iter().any(|(name, _)| *name == expected) {
        return Err(format!("no verdict is called {expected}"));
    }
    let summary =
        format!("{shown} pixels of the {expected} colour over the view, {other} of the other");
    if shown < 80 || 4 * other > shown {
        return Err(format!("the verdict {expected} is not shown: {summary}"));
    }
    Ok(summary)
}

/// That an opening is drawn in the view: a line of its pink, some hundreds of pixels.
fn check_opening(shot: &Shot, view: std::ops::Range<u32>) -> Result<String, String> {
    let near = |p: [u8; 3]| (0..3).all(|c| (p[c] as i32 - OPENING[c] as i32).abs() <= 30);
    let pink = shot.columns(view).filter(|&p| near(p)).count();
    let summary = format!("{pink} pixels of the opening's pink in the view");
    if pink < 300 {
        return Err(format!("no opening is drawn: {summary}"));
    }
    Ok(summary)
}

fn check(path: &str, verdict: Option<&str>, opening: bool) -> Result<String, String> {
    let shot = Shot::read(path)?;
    if shot.width < 2 * PANEL || shot.height < 100 {
        return Err(format!("{}×{} is too small", shot.width, shot.height));
    }
    let (panel, view) = (0..PANEL, PANEL + 100..shot.width);
    let colours = distinct(shot.columns(0..shot.width));
    let view_colours = distinct(shot.columns(view.clone()));
    let differ = |[r, g, b]: [u8; 3]| {
        let d = |a: u8, b: u8| (a as i32 - b as i32).abs();
        d(r, BACKGROUND[0]) + d(g, BACKGROUND[1]) + d(b, BACKGROUND[2]) > 60
    };
    let pixels = shot.columns(view.clone()).count().max(1);
    let drawn = shot.columns(view.clone()).filter(|&p| differ(p)).count() as f64 / pixels as f64;
    let (p, v) = (mean(shot.columns(panel)), mean(shot.columns(view)));
    let panel_vs_view = (0..3).map(|c| (p[c] - v[c]).abs()).sum::<f64>();
    let summary = format!(
        "{colours} colours, {view_colours} in the view, {:.0}% of the view drawn over its \
         background, panel and view means {panel_vs_view:.0} apart",
        100.0 * drawn
    );
    if colours < 64 || view_colours < 32 {
        return Err(format!("too few colours: {summary}"));
    }
    if drawn < 0.05 {
        return Err(format!("the view is empty: {summary}"));
    }
    if panel_vs_view < 6.0 {
        return Err(format!("the panel looks like the view: {summary}"));
    }
    let mut summary = summary;
    if let Some(expected) = verdict {
        let found = check_verdict(&shot, PANEL + 100..shot.width, expected)?;
        summary = format!("{summary}; {found}");
    }
    if opening {
        summary = format!(
            "{summary}; {}",
            check_opening(&shot, PANEL + 100..shot.width)?
        );
    }
    Ok(summary)
}
