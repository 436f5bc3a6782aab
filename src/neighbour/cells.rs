//! The linked-cell search: particles binned into cells at least one cutoff wide, each tested
//! against the particles of its own and the adjacent cells only.

use super::domain::to_image;
use super::{Domain, Image, NeighbourError, NeighbourSearch, PairList, begin_search, check_skin, max_cutoff};
use glam::DVec3;

/// A cell-list search, `O(N)` for a packing of bounded density.
///
/// The cells are at least `2 r_max + skin` wide (the largest cutoff of any pair, so
/// polydisperse radii are handled by the largest one), so a pair within its cutoff lies in the
/// same or adjacent cells. On a periodic axis the grid spans the box `[lo, hi)` and particles
/// outside it are binned by their wrapped position; on a non-periodic axis it spans the
/// particles' bounding box. An axis too short for three cells gets one or two, and each
/// distinct adjacent cell is visited once, so no pair is found twice. The number of cells is
/// capped at twice the number of particles (at least 64): a dilute system gets larger cells.
///
/// Each cell is tested against itself and against each distinct adjacent cell of higher
/// index, so each pair of particles is tested once, reading positions and radii from copies in
/// cell order (contiguous per cell, whatever the order of the input). The pairs found are put
/// in `(i, j)` order by a counting sort on `i` and a sort of each particle's few neighbours.
/// Every pair is decided by the same kernel as [`BruteForce`](super::BruteForce), oriented
/// `i < j` as there: the two produce identical lists.
///
/// The work buffers are freed after each search (a Verlet list searches once in many steps,
/// and they would hold about as much memory as the list). After a search, [`CellList::cell_order`] gives
/// the particles sorted by cell: a solver that permutes its particle arrays into this order
/// before the next search gets neighbours close in memory.
///
/// ```
/// use glam::DVec3;
/// use sinterdem::neighbour::{CellList, Domain, NeighbourSearch, PairList};
/// // A row of touching spheres of radius 0.5 in a periodic 10 x 2.5 x 2.5 box.
/// let x: Vec<_> = (0..10).map(|k| DVec3::new(k as f64 + 0.5, 1.0, 1.0)).collect();
/// let domain = Domain::periodic_box(DVec3::ZERO, DVec3::new(10.0, 2.5, 2.5))?;
/// let mut cells = CellList::new(0.1)?;
/// let mut out = PairList::new();
/// cells.search(&domain, &x, &[0.5; 10], &mut out)?;
/// assert_eq!(out.len(), 10); // nine neighbours in the row and 0-9 across the boundary
/// assert_eq!(cells.dims(), [9, 2, 2]); // cells at least 2 r + skin = 1.1 wide
/// # Ok::<(), sinterdem::neighbour::NeighbourError>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct CellList {
    skin: f64,
    /// Cells per axis of the last search.
    dims: [usize; 3],
    /// Linear cell index of each particle.
    cell_of: Vec<u32>,
    /// CSR over cells: the particles of cell `c` are `order[cell_start[c]..cell_start[c + 1]]`.
    cell_start: Vec<u32>,
    /// Fill cursor of the counting sort.
    cursor: Vec<u32>,
    /// Particle indices sorted by cell, ascending within a cell.
    order: Vec<u32>,
    /// Positions and radii in `order`.
    sorted_x: Vec<DVec3>,
    sorted_r: Vec<f64>,
    /// Per axis and cell coordinate: the number of distinct adjacent coordinates, then them.
    adjacent: [Vec<[u32; 4]>; 3],
    /// Positions, radii and indices of the particles of one cell and its adjacent cells.
    block_x: Vec<DVec3>,
    block_r: Vec<f64>,
    block_id: Vec<u32>,
}

/// How one axis maps positions to cell coordinates.
#[derive(Debug, Clone, Copy)]
struct AxisMap {
    periodic: bool,
    origin: f64,
    /// `1/L` (periodic) or `1/extent` (non-periodic; 0 for a zero extent).
    inv_extent: f64,
    cells: usize,
}

impl AxisMap {
    #[inline(always)]
    fn coordinate(&self, x: f64) -> usize {
        let mut t = (x - self.origin) * self.inv_extent;
        if self.periodic {
            t -= t.floor();
        }
        // Saturating float-to-int cast; the clamp catches t = 1 from round-off.
        ((t * self.cells as f64) as usize).min(self.cells - 1)
    }
}

impl CellList {
    /// A cell-list search with the given skin (m, finite and `>= 0`).
    ///
    /// # Errors
    /// [`NeighbourError::Parameter`] naming `skin`.
    pub fn new(skin: f64) -> Result<Self, NeighbourError> {
        Ok(Self {
            skin: check_skin(skin)?,
            ..Self::default()
        })
    }

    /// Cells per axis used by the last search (`[0; 3]` before the first).
    #[must_use]
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The particles of the last search sorted by cell (cells in x-fastest order, particles
    /// ascending within a cell): a permutation of `0..N` that a solver may use to reorder its
    /// arrays for locality.
    #[must_use]
    pub fn cell_order(&self) -> &[u32] {
        &self.order
    }

    /// Chooses the grid: per axis the origin, extent and number of cells.
    fn grid(&self, domain: &Domain, positions: &[DVec3], cutoff: f64) -> [AxisMap; 3] {
        let n = positions.len();
        let (mut min, mut max) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        for &x in positions {
            min = min.min(x);
            max = max.max(x);
        }
        let periodic = domain.periodic();
        let mut origin = [0.0; 3];
        let mut extent = [0.0; 3];
        let mut width = [0.0; 3];
        for axis in 0..3 {
            (origin[axis], extent[axis]) = if periodic[axis] {
                (domain.lo()[axis], domain.period()[axis])
            } else {
                (min[axis], max[axis] - min[axis])
            };
            // The cells must be wider than the cutoff by more than the round-off of binning
            // and of the pair kernel, which grows with the magnitude of the coordinates.
            let scale = origin[axis].abs().max(min[axis].abs()).max(max[axis].abs()) + extent[axis];
            width[axis] = cutoff * (1.0 + 1e-9) + 64.0 * f64::EPSILON * scale;
        }
        let max_cells = (2 * n).clamp(64, u32::MAX as usize / 2) as f64;
        let mut cells = [1usize; 3];
        let mut grow = 1.0f64;
        for _ in 0..200 {
            let mut total = 1.0;
            for axis in 0..3 {
                let k = (extent[axis] / (width[axis] * grow)).floor();
                let k = if k >= 1.0 { k.min(max_cells) } else { 1.0 };
                cells[axis] = k as usize;
                total *= k;
            }
            if total <= max_cells {
                break;
            }
            grow *= (total / max_cells).cbrt().max(1.01);
        }
        if cells.iter().map(|&k| k as f64).product::<f64>() > max_cells {
            cells = [1; 3]; // not reached for finite input, kept as a guard
        }
        core::array::from_fn(|axis| AxisMap {
            periodic: periodic[axis],
            origin: origin[axis],
            inv_extent: if extent[axis] > 0.0 {
                1.0 / extent[axis]
            } else {
                0.0
            },
            cells: cells[axis],
        })
    }

    /// Bins the particles: `cell_of`, the counting sort into `order`, the sorted copies.
    fn bin(&mut self, maps: &[AxisMap; 3], positions: &[DVec3], radii: &[f64]) {
        let [nx, ny, nz] = maps.map(|m| m.cells);
        let total = nx * ny * nz;
        self.cell_of.clear();
        self.cell_of.extend(positions.iter().map(|x| {
            let (cx, cy, cz) = (
                maps[0].coordinate(x.x),
                maps[1].coordinate(x.y),
                maps[2].coordinate(x.z),
            );
            (cx + nx * (cy + ny * cz)) as u32
        }));
        self.cell_start.clear();
        self.cell_start.resize(total + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..total {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_start[..total]);
        self.order.clear();
        self.order.resize(positions.len(), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cursor[c as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
        self.sorted_x.clear();
        self.sorted_x
            .extend(self.order.iter().map(|&i| positions[i as usize]));
        self.sorted_r.clear();
        self.sorted_r
            .extend(self.order.iter().map(|&i| radii[i as usize]));
        for (axis, map) in maps.iter().enumerate() {
            let k = map.cells;
            let table = &mut self.adjacent[axis];
            table.clear();
            table.extend((0..k).map(|c| {
                let c = c as u32;
                let k = k as u32;
                if map.periodic {
                    match k {
                        1 => [1, 0, 0, 0],
                        2 => [2, 0, 1, 0],
                        _ => [3, (c + k - 1) % k, c, (c + 1) % k],
                    }
                } else {
                    let mut entry = [0u32; 4];
                    for a in c.saturating_sub(1)..(c + 2).min(k) {
                        entry[0] += 1;
                        entry[entry[0] as usize] = a;
                    }
                    entry
                }
            }));
        }
        self.dims = [nx, ny, nz];
    }
}

impl NeighbourSearch for CellList {
    fn skin(&self) -> f64 {
        self.skin
    }

    fn search(
        &mut self,
        domain: &Domain,
        positions: &[DVec3],
        radii: &[f64],
        out: &mut PairList,
    ) -> Result<(), NeighbourError> {
        let n = begin_search(out, positions, radii)?;
        let skin = self.skin;
        let cutoff = max_cutoff(radii, skin);
        let maps = self.grid(domain, positions, cutoff);
        self.bin(&maps, positions, radii);
        // Two passes over the same pairs: count them per particle, then put each in its
        // place in the list (no buffer of the pairs besides the list itself).
        out.begin_counting(n);
        if cutoff > 0.0 {
            // No pair can be closer than a cutoff of zero; otherwise search.
            let found = self.find_pairs(domain, |i, _, _| out.count(i));
            if let Err(e) = found {
                out.clear();
                self.release_scratch();
                return Err(e);
            }
        }
        let mut cursor = core::mem::take(&mut self.cursor);
        if let Err(e) = out.end_counting(&mut cursor) {
            self.release_scratch();
            return Err(e);
        }
        if cutoff > 0.0 {
            // The same search again: it found no image out of range the first time.
            let _ = self.find_pairs(domain, |i, j, image| out.place(&mut cursor, i, j, image));
        }
        out.end_placing();
        self.release_scratch();
        Ok(())
    }
}

impl CellList {
    /// Frees the work buffers of a search (all but [`cell_order`](Self::cell_order) and the
    /// small per-axis tables): between two builds of a Verlet list they would hold about as
    /// much memory as the pair list itself, for a search that runs once in many steps.
    fn release_scratch(&mut self) {
        self.cell_of = Vec::new();
        self.cell_start = Vec::new();
        self.cursor = Vec::new();
        self.sorted_x = Vec::new();
        self.sorted_r = Vec::new();
        self.block_x = Vec::new();
        self.block_r = Vec::new();
        self.block_id = Vec::new();
    }

    /// Every pair within its cutoff to `emit` as `(i, j, image)`, `i < j`, in cell order.
    ///
    /// For each cell the particles of the cell itself and of its distinct adjacent cells of
    /// higher index are gathered into one contiguous block, the cell's own first; each own
    /// particle is then tested against the rest of the block after it. So every unordered pair
    /// of cells, and so every pair of particles, is tested once, in long branch-free inner
    /// loops over contiguous data.
    fn find_pairs(
        &mut self,
        domain: &Domain,
        mut emit: impl FnMut(u32, u32, Image),
    ) -> Result<(), NeighbourError> {
        let [nx, ny, _] = self.dims;
        let skin = self.skin;
        let Self {
            cell_start,
            order,
            sorted_x,
            sorted_r,
            adjacent: [ax, ay, az],
            block_x,
            block_r,
            block_id,
            ..
        } = self;
        let mut overflow = None;
        for (cz, &ez) in az.iter().enumerate() {
            for (cy, &ey) in ay.iter().enumerate() {
                for (cx, &ex) in ax.iter().enumerate() {
                    let c = cx + nx * (cy + ny * cz);
                    let (a0, a1) = (cell_start[c] as usize, cell_start[c + 1] as usize);
                    if a0 == a1 {
                        continue;
                    }
                    block_x.clear();
                    block_r.clear();
                    block_id.clear();
                    // Element-wise: the ranges hold one or two particles, too few for memcpy.
                    let mut gather = |from: usize, to: usize| {
                        for t in from..to {
                            block_x.push(sorted_x[t]);
                            block_r.push(sorted_r[t]);
                            block_id.push(order[t]);
                        }
                    };
                    gather(a0, a1);
                    for &z in &ez[1..=ez[0] as usize] {
                        for &y in &ey[1..=ey[0] as usize] {
                            let row = (z as usize * ny + y as usize) * nx;
                            for &x in &ex[1..=ex[0] as usize] {
                                let d = row + x as usize;
                                if d > c {
                                    gather(cell_start[d] as usize, cell_start[d + 1] as usize);
                                }
                            }
                        }
                    }
                    for k in 0..a1 - a0 {
                        let (xa, ra, a) = (block_x[k], block_r[k], block_id[k]);
                        let rest = k + 1..block_x.len();
                        let candidates = block_x[rest.clone()]
                            .iter()
                            .zip(&block_r[rest.clone()])
                            .zip(&block_id[rest]);
                        for ((&xb, &rb), &b) in candidates {
                            // The kernel is exactly antisymmetric in (a, b): its decision does
                            // not depend on the order, and the image of the pair oriented
                            // i < j, as the brute force takes it, is -n when a > b.
                            if let Some(n) = domain.within(xa, xb, ra + rb + skin) {
                                let (i, j, n) = if a < b { (a, b, n) } else { (b, a, -n) };
                                match to_image(n) {
                                    Ok(image) => emit(i, j, image),
                                    Err(axis) => {
                                        overflow.get_or_insert(NeighbourError::ImageOutOfRange {
                                            i: i as usize,
                                            j: j as usize,
                                            axis,
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        overflow.map_or(Ok(()), Err)
    }
}
