//! The pattern as PDF at true scale: on one page the size of the whole drawing, or tiled onto
//! A4 or Letter pages. Tiles overlap by [`OVERLAP_MM`] so they can be taped together; each page
//! has a frame round its part, its label (row letter, column number) in the margin, and the
//! drawing includes the 50 mm calibration square. Every line is a vector path and the lettering
//! is drawn with the stroke font, so nothing depends on fonts. The PDF is written by hand: a
//! page tree and one content stream per page.

use super::font::strokes;
use super::{Ink, Pattern, lettering_width};
use glam::DVec2;
use std::fmt::Write;

/// The paper a PDF is printed on.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Paper {
    /// 210 x 297 mm.
    A4,
    /// 8.5 x 11 in.
    Letter,
    /// One page the size of the whole drawing (for a plotter or a print shop).
    None,
}

impl Paper {
    /// The page size in millimetres (portrait), `None` for the drawing's own size.
    pub fn size_mm(self) -> Option<DVec2> {
        match self {
            Paper::A4 => Some(DVec2::new(210.0, 297.0)),
            Paper::Letter => Some(DVec2::new(215.9, 279.4)),
            Paper::None => None,
        }
    }
}

/// The unprinted border of a tiled page (mm).
pub const MARGIN_MM: f64 = 10.0;

/// How much neighbouring tiles repeat of each other (mm).
pub const OVERLAP_MM: f64 = 10.0;

/// Millimetres to PDF points.
const POINTS_PER_MM: f64 = 72.0 / 25.4;

/// How many pages across and down the drawing takes on `paper`.
pub fn tiles(drawing_mm: DVec2, paper: Paper) -> (usize, usize) {
    let Some(page) = paper.size_mm() else {
        return (1, 1);
    };
    let window = page - DVec2::splat(2.0 * MARGIN_MM);
    let count = |extent: f64, window: f64| {
        (((extent - OVERLAP_MM) / (window - OVERLAP_MM)).ceil() as usize).max(1)
    };
    (count(drawing_mm.x, window.x), count(drawing_mm.y, window.y))
}

/// The PDF document of `pattern` on `paper`.
pub fn to_pdf(pattern: &Pattern, paper: Paper) -> Vec<u8> {
    let drawing = pattern.drawing_size();
    let art = artwork(pattern);
    let mut pages = Vec::new();
    match paper.size_mm() {
        None => pages.push((drawing, art.clone())),
        Some(page) => {
            let window = page - DVec2::splat(2.0 * MARGIN_MM);
            let step = window - DVec2::splat(OVERLAP_MM);
            let (columns, rows) = tiles(drawing, paper);
            for row in 0..rows {
                for column in 0..columns {
                    // Row A is the top of the drawing, as it is read.
                    let corner = DVec2::new(
                        column as f64 * step.x,
                        drawing.y - window.y - row as f64 * step.y,
                    );
                    pages.push((page, tile(&art, corner, window, row, column)));
                }
            }
        }
    }
    write_document(&pages)
}

/// The drawing's content stream in millimetres, y up (PDF's own orientation).
fn artwork(pattern: &Pattern) -> String {
    let mut s = String::new();
    for mark in pattern.marks() {
        let (rgb, dash) = match mark.ink {
            Ink::Cut | Ink::Notch | Ink::Lettering | Ink::Grain => ("0 0 0", ""),
            Ink::Seam => ("0.4 0.4 0.4", "[3 1.5] 0"),
            Ink::Hem => ("0.12 0.37 0.75", "[6 1.5 1 1.5] 0"),
        };
        stroke(&mut s, rgb, mark.width_mm, dash, &mark.points, mark.closed);
    }
    s
}

/// One tile: the part of the drawing from `corner` over `window`, clipped, framed and labelled.
fn tile(art: &str, corner: DVec2, window: DVec2, row: usize, column: usize) -> String {
    let mut s = String::new();
    let m = MARGIN_MM;
    let _ = writeln!(s, "q {m} {m} {:.3} {:.3} re W n", window.x, window.y);
    let _ = writeln!(s, "1 0 0 1 {:.3} {:.3} cm", m - corner.x, m - corner.y);
    s.push_str(art);
    let _ = writeln!(s, "Q");
    let frame = [
        DVec2::splat(m),
        DVec2::new(m + window.x, m),
        DVec2::new(m + window.x, m + window.y),
        DVec2::new(m, m + window.y),
    ];
    stroke(&mut s, "0.6 0.6 0.6", 0.2, "", &frame, true);
    let letter = (b'A' + (row % 26) as u8) as char;
    lettering(
        &mut s,
        &format!("{letter}{}", column + 1),
        DVec2::new(m + 0.5 * window.x, 0.5 * m),
        4.0,
    );
    s
}

/// Strokes a polyline: `rgb` colour, `width` mm, `dash` pattern ("" for solid).
fn stroke(s: &mut String, rgb: &str, width: f64, dash: &str, points: &[DVec2], closed: bool) {
    let Some((first, rest)) = points.split_first() else {
        return;
    };
    let dash = if dash.is_empty() { "[] 0" } else { dash };
    let _ = write!(
        s,
        "{rgb} RG {width} w {dash} d {:.3} {:.3} m",
        first.x, first.y
    );
    for p in rest {
        let _ = write!(s, " {:.3} {:.3} l", p.x, p.y);
    }
    let _ = writeln!(s, " {}", if closed { "s" } else { "S" });
}

/// Draws `text` with the stroke font.
fn lettering(s: &mut String, text: &str, centre: DVec2, height: f64) {
    let width = lettering_width(height);
    for line in strokes(text, centre, height) {
        stroke(s, "0 0 0", width, "", &line, false);
    }
}

/// Writes the PDF: catalog, page tree, and per page its page object and content stream (the
/// content in millimetres, scaled to points by the stream's first operator).
fn write_document(pages: &[(DVec2, String)]) -> Vec<u8> {
    let mut out: Vec<u8> = b"%PDF-1.4\n".to_vec();
    let mut offsets = Vec::new();
    let mut object = |out: &mut Vec<u8>, body: &[u8]| {
        offsets.push(out.len());
        out.extend(format!("{} 0 obj\n", offsets.len()).as_bytes());
        out.extend(body);
        out.extend(b"\nendobj\n");
    };
    let kids: Vec<String> = (0..pages.len())
        .map(|i| format!("{} 0 R", 3 + 2 * i))
        .collect();
    object(&mut out, b"<< /Type /Catalog /Pages 2 0 R >>");
    object(
        &mut out,
        format!(
            "<< /Type /Pages /Kids [{}] /Count {} >>",
            kids.join(" "),
            pages.len()
        )
        .as_bytes(),
    );
    for (i, (size, content)) in pages.iter().enumerate() {
        let points = *size * POINTS_PER_MM;
        object(
            &mut out,
            format!(
                "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {:.3} {:.3}] /Resources << >> /Contents {} 0 R >>",
                points.x,
                points.y,
                4 + 2 * i
            )
            .as_bytes(),
        );
        let stream = format!(
            "{k:.6} 0 0 {k:.6} 0 0 cm 1 J 1 j\n{content}",
            k = POINTS_PER_MM
        );
        let mut body = format!("<< /Length {} >>\nstream\n", stream.len()).into_bytes();
        body.extend(stream.as_bytes());
        body.extend(b"\nendstream");
        object(&mut out, &body);
    }
    let xref = out.len();
    out.extend(format!("xref\n0 {}\n0000000000 65535 f \n", offsets.len() + 1).as_bytes());
    for offset in &offsets {
        out.extend(format!("{offset:010} 00000 n \n").as_bytes());
    }
    out.extend(
        format!(
            "trailer\n<< /Size {} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n",
            offsets.len() + 1
        )
        .as_bytes(),
    );
    out
}
