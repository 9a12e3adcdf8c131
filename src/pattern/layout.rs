//! Lays the pieces out on a sheet of a given width, as a cutter lays them on fabric: each
//! piece turned so its smallest enclosing rectangle is upright (long side across the sheet,
//! or along it when too wide), then shelves filled left to right, tallest pieces first.

use super::{PatternError, PatternOptions, Piece};
use geo::MinimumRotatedRect;
use glam::DVec2;

/// Places `pieces` (rotating and moving them) and returns the sheet used: the given width and
/// the length needed.
pub fn lay_out(pieces: &mut [Piece], options: &PatternOptions) -> Result<DVec2, PatternError> {
    let gap = options.gap_mm;
    let room = options.sheet_width_mm - 2.0 * gap;
    for piece in pieces.iter_mut() {
        transform(piece, rotation(-upright_angle(&piece.cut)));
        let size = extent(&piece.cut).1;
        if size.x > room {
            transform(piece, rotation(std::f64::consts::FRAC_PI_2));
        }
        let size = extent(&piece.cut).1;
        if size.x > room {
            return Err(PatternError::TooWide {
                patch: piece.patch.0,
                width: size.x.min(size.y),
                height: size.x.max(size.y),
                sheet: options.sheet_width_mm,
            });
        }
    }
    let mut order: Vec<usize> = (0..pieces.len()).collect();
    order.sort_by(|&a, &b| {
        let h = |i: usize| extent(&pieces[i].cut).1.y;
        h(b).total_cmp(&h(a)).then(a.cmp(&b))
    });
    let (mut x, mut y, mut shelf) = (gap, gap, 0.0f64);
    for i in order {
        let (min, size) = extent(&pieces[i].cut);
        if x + size.x > gap + room && x > gap {
            y += shelf + gap;
            x = gap;
            shelf = 0.0;
        }
        let offset = DVec2::new(x, y) - min;
        transform(&mut pieces[i], |p| p + offset);
        x += size.x + gap;
        shelf = shelf.max(size.y);
    }
    Ok(DVec2::new(options.sheet_width_mm, y + shelf + gap))
}

/// The angle of the long side of the cut line's smallest enclosing rectangle.
fn upright_angle(outline: &[DVec2]) -> f64 {
    let points: geo::MultiPoint<f64> = outline
        .iter()
        .map(|p| geo::point!(x: p.x, y: p.y))
        .collect();
    let Some(rect) = points.minimum_rotated_rect() else {
        return 0.0;
    };
    let c: Vec<DVec2> = rect
        .exterior()
        .coords()
        .map(|c| DVec2::new(c.x, c.y))
        .collect();
    if c.len() < 3 {
        return 0.0;
    }
    let (a, b) = (c[1] - c[0], c[2] - c[1]);
    let long = if a.length() >= b.length() { a } else { b };
    long.y.atan2(long.x)
}

/// A rotation about the origin by `angle`.
fn rotation(angle: f64) -> impl Fn(DVec2) -> DVec2 {
    let turn = DVec2::from_angle(angle);
    move |p| turn.rotate(p)
}

/// Moves every point of a piece by `f` (a rotation or a translation; notch directions turn
/// with it).
fn transform(piece: &mut Piece, f: impl Fn(DVec2) -> DVec2) {
    let origin = f(DVec2::ZERO);
    for p in piece.stitch.iter_mut().chain(piece.cut.iter_mut()) {
        *p = f(*p);
    }
    for notch in &mut piece.notches {
        notch.at = f(notch.at);
        notch.outward = (f(notch.outward) - origin).normalize_or_zero();
    }
    for label in &mut piece.labels {
        label.at = f(label.at);
    }
}

/// The lower corner and the size of a point set's bounding box.
pub fn extent(points: &[DVec2]) -> (DVec2, DVec2) {
    let min = points.iter().copied().fold(DVec2::INFINITY, DVec2::min);
    let max = points.iter().copied().fold(DVec2::NEG_INFINITY, DVec2::max);
    (min, max - min)
}
