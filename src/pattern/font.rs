//! A small stroke font (digits and capital letters as polylines), so that every number on a
//! printed pattern is drawn as paths and prints the same everywhere, with no font to embed.

use glam::DVec2;

/// Glyph cell: 4 units wide, 6 tall, y up; each glyph is a list of polylines through grid
/// points, written as `x,y` pairs separated by spaces, polylines separated by `|`.
fn glyph(c: char) -> &'static str {
    match c {
        '0' => "0,0 4,0 4,6 0,6 0,0 4,6",
        '1' => "1,5 2,6 2,0|1,0 3,0",
        '2' => "0,5 1,6 3,6 4,5 4,4 0,0 4,0",
        '3' => "0,6 4,6 2,4 3,4 4,3 4,1 3,0 1,0 0,1",
        '4' => "3,0 3,6 0,2 4,2",
        '5' => "4,6 0,6 0,3 3,3 4,2 4,1 3,0 0,0",
        '6' => "4,6 1,6 0,5 0,1 1,0 3,0 4,1 4,2 3,3 0,3",
        '7' => "0,6 4,6 1,0",
        '8' => "1,3 0,4 0,5 1,6 3,6 4,5 4,4 3,3 1,3 0,2 0,1 1,0 3,0 4,1 4,2 3,3",
        '9' => "4,3 1,3 0,4 0,5 1,6 3,6 4,5 4,1 3,0 0,0",
        'A' => "0,0 0,4 2,6 4,4 4,0|0,3 4,3",
        'B' => "0,0 0,6 3,6 4,5 4,4 3,3 0,3|3,3 4,2 4,1 3,0 0,0",
        'C' => "4,6 1,6 0,5 0,1 1,0 4,0",
        'D' => "0,0 0,6 3,6 4,5 4,1 3,0 0,0",
        'E' => "4,6 0,6 0,0 4,0|0,3 3,3",
        'F' => "4,6 0,6 0,0|0,3 3,3",
        'G' => "4,5 3,6 1,6 0,5 0,1 1,0 3,0 4,1 4,3 2,3",
        'H' => "0,0 0,6|4,0 4,6|0,3 4,3",
        'I' => "1,6 3,6|2,6 2,0|1,0 3,0",
        'J' => "4,6 4,1 3,0 1,0 0,1",
        'K' => "0,0 0,6|4,6 0,2|1,3 4,0",
        'L' => "0,6 0,0 4,0",
        'M' => "0,0 0,6 2,3 4,6 4,0",
        'N' => "0,0 0,6 4,0 4,6",
        'O' => "1,0 3,0 4,1 4,5 3,6 1,6 0,5 0,1 1,0",
        'P' => "0,0 0,6 3,6 4,5 4,4 3,3 0,3",
        'Q' => "1,0 3,0 4,1 4,5 3,6 1,6 0,5 0,1 1,0|2,2 4,0",
        'R' => "0,0 0,6 3,6 4,5 4,4 3,3 0,3|2,3 4,0",
        'S' => "4,5 3,6 1,6 0,5 0,4 1,3 3,3 4,2 4,1 3,0 1,0 0,1",
        'T' => "0,6 4,6|2,6 2,0",
        'U' => "0,6 0,1 1,0 3,0 4,1 4,6",
        'V' => "0,6 2,0 4,6",
        'W' => "0,6 1,0 2,3 3,0 4,6",
        'X' => "0,0 4,6|0,6 4,0",
        'Y' => "0,6 2,3 4,6|2,3 2,0",
        'Z' => "0,6 4,6 0,0 4,0",
        '-' => "1,3 3,3",
        '.' => "2,0 2,1",
        '/' => "0,0 4,6",
        _ => "",
    }
}

/// The polylines that draw `text` with letters `height` tall, centred on `centre`.
pub fn strokes(text: &str, centre: DVec2, height: f64) -> Vec<Vec<DVec2>> {
    let unit = height / 6.0;
    let advance = 5.0 * unit;
    let origin = centre - DVec2::new(0.5 * width(text, height), 0.5 * height);
    text.chars()
        .enumerate()
        .flat_map(|(i, c)| {
            let corner = origin + DVec2::new(i as f64 * advance, 0.0);
            glyph(c.to_ascii_uppercase())
                .split('|')
                .filter(|line| !line.is_empty())
                .map(move |line| {
                    line.split_whitespace()
                        .filter_map(|pair| {
                            let (x, y) = pair.split_once(',')?;
                            Some(corner + DVec2::new(x.parse().ok()?, y.parse().ok()?) * unit)
                        })
                        .collect()
                })
                .collect::<Vec<Vec<DVec2>>>()
        })
        .collect()
}

/// The width of `text` drawn with letters `height` tall.
pub fn width(text: &str, height: f64) -> f64 {
    let unit = height / 6.0;
    (text.chars().count() as f64 * 5.0 * unit - unit).max(0.0)
}

/// Whether every character of `text` has a glyph (a space draws nothing and is fine).
pub fn can_draw(text: &str) -> bool {
    text.chars()
        .all(|c| c == ' ' || !glyph(c.to_ascii_uppercase()).is_empty())
}
