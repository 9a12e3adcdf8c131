//! Mirror pairs cut on folded fabric: a symmetric design's pair of mirror-image patches cut
//! from one piece through both layers of fabric folded in half lengthwise (selvages
//! together), as commercial patterns mark "cut 2". The piece is placed once, on a layout half
//! the fabric's width.

use super::{EdgeKind, PatternOptions, Piece};
use crate::segment::symmetry::MirrorPairs;
use crate::segment::{PatchId, SeamId};
use std::borrow::Cow;

/// How many of a piece to cut.
#[derive(Clone, Copy)]
pub(super) enum Cut<'a> {
    /// One, from one layer.
    Once,
    /// Two, mirrored, through both layers: the piece and its `twin`, whose seams are
    /// `pairs`'s images of the piece's.
    Pair {
        twin: PatchId,
        pairs: &'a MirrorPairs,
    },
}

impl<'a> Cut<'a> {
    /// How many of `patch`'s piece to cut, with the pairs of a folded pattern (if folded).
    pub(super) fn of(patch: PatchId, pairs: Option<&'a MirrorPairs>) -> Cut<'a> {
        pairs
            .and_then(|pairs| {
                Some(Cut::Pair {
                    twin: pairs.twin_of(patch)?,
                    pairs,
                })
            })
            .unwrap_or(Cut::Once)
    }

    /// How many copies are cut.
    pub(super) fn copies(&self) -> f64 {
        match self {
            Cut::Once => 1.0,
            Cut::Pair { .. } => 2.0,
        }
    }

    /// The number of `patch`'s piece: on a pair, "3/5", its twin being piece 5.
    pub(super) fn piece_text(&self, patch: PatchId) -> String {
        match self {
            Cut::Pair { twin, .. } => format!("{}/{}", patch.0 + 1, twin.0 + 1),
            Cut::Once => (patch.0 + 1).to_string(),
        }
    }

    /// What the piece says.
    pub(super) fn text(&self) -> &'static str {
        match self {
            Cut::Once => "CUT 1",
            Cut::Pair { .. } => "CUT 2 MIRRORED",
        }
    }

    /// Seam `id`'s number as the piece shows it: on a pair, "3/7" where the twin sews along
    /// seam 7 in place of 3 (one number for a seam that is its own image).
    pub(super) fn seam_text(&self, id: SeamId) -> String {
        match self {
            Cut::Pair { pairs, .. } if pairs.image(id) != id => {
                format!("{}/{}", id.0 + 1, pairs.image(id).0 + 1)
            }
            _ => (id.0 + 1).to_string(),
        }
    }
}

/// The pieces of a folded pattern: each pair's twin (its larger patch id) left out, and the
/// options of its layout, on half the fabric's width.
pub(super) fn fold<'o>(
    pieces: Vec<Piece>,
    uprights: Vec<f64>,
    pairs: &MirrorPairs,
    options: &'o PatternOptions,
) -> (Vec<Piece>, Vec<f64>, Cow<'o, PatternOptions>) {
    let (pieces, uprights): (Vec<Piece>, Vec<f64>) = pieces
        .into_iter()
        .zip(uprights)
        .filter(|(piece, _)| pairs.paired_with(piece.patch).is_none())
        .unzip();
    let mut half = options.clone();
    half.sheet_width_mm *= 0.5;
    (pieces, uprights, Cow::Owned(half))
}

/// The title block's lines for the fabric of a pattern laid out `layout_mm` wide (its width,
/// and how it is folded where a piece is cut in pairs), and the line counting its pieces
/// (`cuts`).
pub(super) fn fabric_lines(layout_mm: f64, cuts: &[Cut]) -> (Vec<String>, String) {
    let pairs = cuts
        .iter()
        .filter(|c| matches!(c, Cut::Pair { .. }))
        .count();
    if pairs == 0 {
        return (
            vec![format!("FABRIC {layout_mm:.0} MM WIDE")],
            format!("{} PIECES CUT 1 EACH", cuts.len()),
        );
    }
    (
        vec![
            format!("FABRIC {:.0} MM WIDE", 2.0 * layout_mm),
            format!("FOLDED IN HALF TO {layout_mm:.0} MM WITH THE FOLD AT LEFT"),
        ],
        format!(
            "{} PIECES - {} CUT 1 FROM ONE LAYER AND {pairs} CUT 2 MIRRORED",
            cuts.len(),
            cuts.len() - pairs
        ),
    )
}

/// The pieces as they will be cut from a folded pattern: each twin replaced by its pair's
/// piece, renamed to the twin and its seams to their mirror images (what the seams are
/// matched on, since that is the cloth a twin's neighbours are sewn to).
pub(super) fn as_cut(pieces: &[Piece], pairs: &MirrorPairs) -> Vec<Piece> {
    pieces
        .iter()
        .map(|piece| {
            let Some(kept) = pairs.paired_with(piece.patch) else {
                return piece.clone();
            };
            let Some(original) = pieces.iter().find(|p| p.patch == kept) else {
                return piece.clone();
            };
            let mut copy = original.clone();
            copy.patch = piece.patch;
            for run in &mut copy.runs {
                if let EdgeKind::Seam(id) = run.kind {
                    run.kind = EdgeKind::Seam(pairs.image(id));
                }
            }
            copy
        })
        .collect()
}

/// Where a folded pattern prints seam `seam` of `patch`'s piece: a twin's on its pair's
/// piece, at the seam's mirror image; any other where it is.
pub(super) fn printed_as(pairs: &MirrorPairs, patch: PatchId, seam: SeamId) -> (PatchId, SeamId) {
    match pairs.paired_with(patch) {
        Some(kept) => (kept, pairs.image(seam)),
        None => (patch, seam),
    }
}
