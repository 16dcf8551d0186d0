//! VTK XML files of a finished run, for ParaView (`beamfrac run --vtk`, `beamfrac export`).
//!
//! - `lattice.vtu` (UnstructuredGrid): the `L³` nodes at their integer positions, node `n` as
//!   point `n` (docs/model.md "Indexing"), and one line cell per beam slot that holds a beam, intact or
//!   broken, in ascending slot order (`3L²(L−1)` cells). Cell data: `beam` (slot index),
//!   `broken_step` (0 for an intact beam, [`NOTCH_STEP`] (−1) for a beam of the edge notch
//!   removed before loading, else the `step` of its break in `events.jsonl`),
//!   `axis` (0 = X, 1 = Y, 2 = Z), `t_A`, `t_M` (from `thresholds.json`). Point data `part`:
//!   [`PART_FLOATING`] (0), [`PART_LOWER`] (1), [`PART_UPPER`] (2), the final part of each node
//!   from the intact beams after the last break: lower = joined to the bottom plane
//!   ([`lattice::lower_part`], the set the crack surface is read from), floating = joined to
//!   neither plane ([`lattice::floating_nodes`]), upper = the rest (joined to the top plane;
//!   after the split no node is joined to both).
//!   Periodic sides (docs/model.md "Model variants"): a wrap beam is drawn where it sits topologically,
//!   from its node at `x = L−1` (`y = L−1`) to an image point one step further, at `x = L`
//!   (`y = L`), not across the cube to the node at `x = 0` it joins. The image points follow
//!   the `L³` nodes, one per wrap beam in slot order, each with the `part` of the node it
//!   images; `2L³ + L²(L−1)` cells.
//! - `crack_surface.vtu` (UnstructuredGrid): point `x + L·y` at `(x, y, h(x, y))` with point
//!   data `height` = `h(x, y)` (docs/model.md "Crack surface"), and one quad cell per grid square,
//!   corners `(x, y), (x+1, y), (x+1, y+1), (x, y+1)`, x fastest. An unstructured grid
//!   rather than a StructuredGrid (.vts) or PolyData (.vtp) because meshio reads only .vtu of
//!   the XML formats.
//!
//! Contract: ASCII XML (VTK file version 1.0, 64-bit offsets), every float written so that it
//! reads back exactly (Rust's shortest round-trip form). Files are written atomically.
//! Why ASCII: the files are small (about 80 bytes a beam), and readable by eye and by any
//! reader; ParaView, VTK's `vtkXMLUnstructuredGridReader` and meshio read them.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use fracture::{BreakEvent, ThresholdSet, crack_surface};
use lattice::{IntactBeams, Lattice, floating_nodes, lower_part};
use roughness::HeightMap;

use crate::output::write_atomic;

/// `part` of a node joined to neither plane at the end.
pub const PART_FLOATING: i32 = 0;
/// `part` of a node of the lower part (joined to the bottom plane).
pub const PART_LOWER: i32 = 1;
/// `part` of a node of the upper part (joined to the top plane).
pub const PART_UPPER: i32 = 2;

/// File name of the lattice.
pub const LATTICE_FILE: &str = "lattice.vtu";
/// File name of the crack surface.
pub const SURFACE_FILE: &str = "crack_surface.vtu";

/// VTK's cell type code of a two-point line.
const VTK_LINE: u8 = 3;
/// VTK's cell type code of a four-point quadrilateral.
const VTK_QUAD: u8 = 9;

/// What the VTK files show of one finished run, checked for consistency.
pub struct RunPicture<'a> {
    thresholds: &'a ThresholdSet,
    /// Break step per beam slot (0 = not broken).
    broken_step: Vec<i64>,
    /// Final part per node.
    part: Vec<i32>,
    heights: &'a HeightMap,
}

/// `broken_step` of a beam of the edge notch (removed before loading, not a break).
pub const NOTCH_STEP: i64 = -1;

impl<'a> RunPicture<'a> {
    /// Replays `events` on the intact lattice of `thresholds`, less the edge notch of depth
    /// `notch` (docs/model.md "Model variants"), and finds the final parts.
    /// Errors if an event names a beam that does not exist or broke before, or if the crack
    /// surface of the final lower part is not `heights`.
    pub fn new(
        thresholds: &'a ThresholdSet,
        events: &[BreakEvent],
        heights: &'a HeightMap,
        notch: usize,
    ) -> Result<Self> {
        let lattice = thresholds.lattice();
        let mut intact = IntactBeams::all(lattice);
        let mut broken_step = vec![0i64; lattice.slot_count()];
        for b in fracture::notch_beams(lattice, notch)? {
            broken_step[b] = NOTCH_STEP;
            intact.remove(b)?;
        }
        for (i, e) in events.iter().enumerate() {
            if e.step != i + 1 {
                bail!("event {} has step {} (steps count from 1)", i + 1, e.step);
            }
            if e.beam >= lattice.slot_count() || !lattice.beam_exists(e.beam) {
                bail!("step {}: beam {} is not in the lattice", e.step, e.beam);
            }
            let (x, y, z, axis) = lattice.beam_coords(e.beam);
            if (x, y, z, axis.index()) != (e.x, e.y, e.z, e.axis) {
                bail!(
                    "step {}: beam {} is at ({x}, {y}, {z}) axis {}, not ({}, {}, {}) axis {}",
                    e.step,
                    e.beam,
                    axis.index(),
                    e.x,
                    e.y,
                    e.z,
                    e.axis
                );
            }
            if broken_step[e.beam] != 0 {
                bail!(
                    "step {}: beam {} already broke at step {}",
                    e.step,
                    e.beam,
                    broken_step[e.beam]
                );
            }
            broken_step[e.beam] = e.step as i64;
            intact.remove(e.beam)?;
        }
        let lower = lower_part(lattice, &intact);
        let floating = floating_nodes(lattice, &intact);
        let part = lower
            .iter()
            .zip(&floating)
            .map(|(&lo, &fl)| match (lo, fl) {
                (true, _) => PART_LOWER,
                (false, true) => PART_FLOATING,
                (false, false) => PART_UPPER,
            })
            .collect();
        let from_parts = crack_surface(lattice, &lower)?;
        if &from_parts != heights {
            bail!("the heights do not match the crack surface left by the broken beams");
        }
        Ok(Self {
            thresholds,
            broken_step,
            part,
            heights,
        })
    }

    fn lattice(&self) -> &Lattice {
        self.thresholds.lattice()
    }

    /// `lattice.vtu` as text.
    pub fn lattice_vtu(&self) -> String {
        let lat = self.lattice();
        let beams: Vec<usize> = lat.beams().collect();
        // periodic sides: an image point per wrap beam, one step past its origin
        let wraps: Vec<usize> = beams
            .iter()
            .copied()
            .filter(|&b| lat.is_wrap_beam(b))
            .collect();
        let points = lat.node_count() + wraps.len();
        let mut s = String::new();
        header(&mut s, "UnstructuredGrid");
        s.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            points,
            beams.len()
        );
        s.push_str("      <PointData Scalars=\"part\">\n");
        array(
            &mut s,
            "Int32",
            "part",
            1,
            self.part
                .iter()
                .chain(wraps.iter().map(|&b| &self.part[lat.beam_ends(b).1]))
                .map(|p| p.to_string()),
        );
        s.push_str("      </PointData>\n");
        s.push_str("      <CellData Scalars=\"broken_step\">\n");
        array(
            &mut s,
            "Int64",
            "beam",
            1,
            beams.iter().map(|b| b.to_string()),
        );
        array(
            &mut s,
            "Int64",
            "broken_step",
            1,
            beams.iter().map(|&b| self.broken_step[b].to_string()),
        );
        array(
            &mut s,
            "Int32",
            "axis",
            1,
            beams
                .iter()
                .map(|&b| lat.beam_origin(b).1.index().to_string()),
        );
        let threshold = |b: usize| {
            self.thresholds
                .get(b)
                .expect("every beam of the lattice has thresholds")
        };
        array(
            &mut s,
            "Float64",
            "t_A",
            1,
            beams.iter().map(|&b| float(threshold(b).axial)),
        );
        array(
            &mut s,
            "Float64",
            "t_M",
            1,
            beams.iter().map(|&b| float(threshold(b).bending)),
        );
        s.push_str("      </CellData>\n");
        s.push_str("      <Points>\n");
        array(
            &mut s,
            "Float64",
            "position",
            3,
            (0..lat.node_count())
                .map(|n| lat.coords(n))
                .chain(wraps.iter().map(|&b| {
                    let (x, y, z, axis) = lat.beam_coords(b);
                    match axis {
                        lattice::Axis::X => (x + 1, y, z),
                        _ => (x, y + 1, z),
                    }
                }))
                .map(|(x, y, z)| format!("{x} {y} {z}")),
        );
        s.push_str("      </Points>\n");
        s.push_str("      <Cells>\n");
        array(
            &mut s,
            "Int64",
            "connectivity",
            1,
            beams.iter().map(|&b| {
                let (i, j) = lat.beam_ends(b);
                let j = match wraps.binary_search(&b) {
                    Ok(k) => lat.node_count() + k,
                    Err(_) => j,
                };
                format!("{i} {j}")
            }),
        );
        array(
            &mut s,
            "Int64",
            "offsets",
            1,
            (1..=beams.len()).map(|k| (2 * k).to_string()),
        );
        array(
            &mut s,
            "UInt8",
            "types",
            1,
            beams.iter().map(|_| VTK_LINE.to_string()),
        );
        s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        s
    }

    /// `crack_surface.vtu` as text.
    pub fn surface_vtu(&self) -> String {
        let h = self.heights;
        let (lx, ly) = (h.lx(), h.ly());
        let point = |x: usize, y: usize| x + lx * y;
        let quads: Vec<[usize; 4]> = (0..ly - 1)
            .flat_map(|y| {
                (0..lx - 1).map(move |x| {
                    [
                        point(x, y),
                        point(x + 1, y),
                        point(x + 1, y + 1),
                        point(x, y + 1),
                    ]
                })
            })
            .collect();
        let points = || (0..ly).flat_map(move |y| (0..lx).map(move |x| (x, y, h.get(x, y))));
        let mut s = String::new();
        header(&mut s, "UnstructuredGrid");
        s.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            lx * ly,
            quads.len()
        );
        s.push_str("      <PointData Scalars=\"height\">\n");
        array(&mut s, "Float64", "height", 1, points().map(|p| float(p.2)));
        s.push_str("      </PointData>\n");
        s.push_str("      <Points>\n");
        array(
            &mut s,
            "Float64",
            "position",
            3,
            points().map(|(x, y, z)| format!("{x} {y} {}", float(z))),
        );
        s.push_str("      </Points>\n");
        s.push_str("      <Cells>\n");
        array(
            &mut s,
            "Int64",
            "connectivity",
            1,
            quads
                .iter()
                .map(|q| format!("{} {} {} {}", q[0], q[1], q[2], q[3])),
        );
        array(
            &mut s,
            "Int64",
            "offsets",
            1,
            (1..=quads.len()).map(|k| (4 * k).to_string()),
        );
        array(
            &mut s,
            "UInt8",
            "types",
            1,
            quads.iter().map(|_| VTK_QUAD.to_string()),
        );
        s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        s
    }

    /// Writes [`LATTICE_FILE`] and [`SURFACE_FILE`] into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        for (name, text) in [
            (LATTICE_FILE, self.lattice_vtu()),
            (SURFACE_FILE, self.surface_vtu()),
        ] {
            let path = dir.join(name);
            write_atomic(&path, text.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(())
    }
}

/// Removes VTK files of an earlier run from `dir`, so that none is taken for this run's.
pub fn remove_stale(dir: &Path) -> Result<()> {
    for name in [LATTICE_FILE, SURFACE_FILE] {
        let path = dir.join(name);
        if path.exists() {
            std::fs::remove_file(&path)
                .with_context(|| format!("cannot remove {}", path.display()))?;
        }
    }
    Ok(())
}

fn header(s: &mut String, kind: &str) {
    s.push_str("<?xml version=\"1.0\"?>\n");
    let _ = writeln!(
        s,
        "<VTKFile type=\"{kind}\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">"
    );
}

/// One ASCII `DataArray`, eight values to a line.
fn array(
    s: &mut String,
    ty: &str,
    name: &str,
    components: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = write!(s, "        <DataArray type=\"{ty}\" Name=\"{name}\"");
    if components > 1 {
        let _ = write!(s, " NumberOfComponents=\"{components}\"");
    }
    s.push_str(" format=\"ascii\">\n");
    for (i, v) in values.enumerate() {
        s.push_str(if i % 8 == 0 { "          " } else { " " });
        s.push_str(&v);
        if i % 8 == 7 {
            s.push('\n');
        }
    }
    if !s.ends_with('\n') {
        s.push('\n');
    }
    s.push_str("        </DataArray>\n");
}

/// The shortest text that reads back as `v`, in exponent form for very small or large values.
fn float(v: f64) -> String {
    if v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::float;

    #[test]
    fn floats_read_back_exactly() {
        for v in [
            0.0,
            1.0,
            3.0,
            0.1,
            1.0 / 3.0,
            1e-300,
            2.5e-5,
            7e20,
            f64::MIN_POSITIVE,
        ] {
            let s = float(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
        assert_eq!(float(3.0), "3");
        assert_eq!(float(2.5e-5), "2.5e-5");
    }
}
