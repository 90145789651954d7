//! Synthetic networks: `grid:RxC` and the embedded default `downtown`.

use super::graph::{Link, LinkClass, Node, RoadNetwork};
use crate::ids::NodeId;
use crate::units::Seconds;

/// Spacing of `grid:RxC` nodes in metres.
pub const GRID_SPACING_M: i64 = 200;
/// Free-flow speed on `grid:RxC` links in metres per second (36 km/h: 20 s per link).
pub const GRID_SPEED_MPS: i64 = 10;

/// A `rows × cols` grid of two-way streets, [`GRID_SPACING_M`] apart at [`GRID_SPEED_MPS`].
/// Node `(i, j)` (row `i`, column `j`) has id `i·cols + j`.
pub fn grid(rows: usize, cols: usize) -> RoadNetwork {
    let mut net = RoadNetwork::new(format!("grid:{rows}x{cols}"));
    for i in 0..rows {
        for j in 0..cols {
            net.add_node(Node {
                x: (j as i64 * GRID_SPACING_M) as f64,
                y: (i as i64 * GRID_SPACING_M) as f64,
                through: true,
            });
        }
    }
    let link = Link {
        length_m: GRID_SPACING_M,
        free_flow_s: GRID_SPACING_M / GRID_SPEED_MPS,
        capacity_vph: 1800.0,
        bpr_b: 0.15,
        bpr_power: 4.0,
        class: LinkClass::Local,
    };
    let id = |i: usize, j: usize| NodeId((i * cols + j) as u32);
    for i in 0..rows {
        for j in 0..cols {
            if j + 1 < cols {
                net.add_link(id(i, j), id(i, j + 1), link.clone());
                net.add_link(id(i, j + 1), id(i, j), link.clone());
            }
            if i + 1 < rows {
                net.add_link(id(i, j), id(i + 1, j), link.clone());
                net.add_link(id(i + 1, j), id(i, j), link.clone());
            }
        }
    }
    net
}

/// Columns (north–south streets) of the `downtown` network.
pub const DOWNTOWN_COLS: usize = 17;
/// Rows (east–west streets) of the `downtown` network.
pub const DOWNTOWN_ROWS: usize = 16;
/// East–west extent in metres (the paper's Downtown Toronto: 3.14 km).
pub const DOWNTOWN_WIDTH_M: f64 = 3140.0;
/// North–south extent in metres (3.31 km).
pub const DOWNTOWN_HEIGHT_M: f64 = 3310.0;

const ARTERIAL_KMH: f64 = 50.0;
const LOCAL_KMH: f64 = 30.0;
/// The one north–south local street that is one-way (northbound) in `downtown`.
const ONE_WAY_COL: usize = 10;

/// The embedded default network, standing in for the paper's Downtown Toronto network (3.14 × 3.31 km,
/// 268 nodes, 839 links), which is not public.
///
/// A 16 × 17 street grid (196 m × 221 m blocks) with one 2 × 2-node block taken out for a park, which
/// leaves 268 nodes. Every fourth street (and the edges) is a two-way arterial at 50 km/h with
/// 1,800 veh/h per direction; the other streets are locals at 30 km/h with 600 veh/h. East–west local
/// streets are one-way, alternating direction, except the two along the park; one north–south local is
/// one-way northbound; the rest are two-way. The result is strongly connected, with 839 directed links.
/// BPR parameters are the usual `b = 0.15, p = 4`.
pub fn downtown() -> RoadNetwork {
    let (rows, cols) = (DOWNTOWN_ROWS, DOWNTOWN_COLS);
    let dx = DOWNTOWN_WIDTH_M / (cols - 1) as f64;
    let dy = DOWNTOWN_HEIGHT_M / (rows - 1) as f64;
    let park_row = |i: usize| (9..=10).contains(&i);
    let park = |i: usize, j: usize| park_row(i) && (6..=7).contains(&j);
    let arterial_row = |i: usize| i.is_multiple_of(4) || i == rows - 1;
    let arterial_col = |j: usize| j.is_multiple_of(4) || j == cols - 1;

    let mut net = RoadNetwork::new("downtown");
    let mut id = vec![None; rows * cols];
    for i in 0..rows {
        for j in 0..cols {
            if !park(i, j) {
                id[i * cols + j] = Some(net.add_node(Node { x: j as f64 * dx, y: i as f64 * dy, through: true }));
            }
        }
    }
    let make = |len: f64, arterial: bool| {
        let kmh = if arterial { ARTERIAL_KMH } else { LOCAL_KMH };
        Link {
            length_m: len.round() as i64,
            free_flow_s: (len / (kmh / 3.6)).round() as Seconds,
            capacity_vph: if arterial { 1800.0 } else { 600.0 },
            bpr_b: 0.15,
            bpr_power: 4.0,
            class: if arterial { LinkClass::Arterial } else { LinkClass::Local },
        }
    };
    // Direction of a street segment: +1 only forward, -1 only backward, 0 both.
    let row_dir = |i: usize| {
        if arterial_row(i) || park_row(i) {
            0
        } else if i % 2 == 1 {
            1
        } else {
            -1
        }
    };
    let col_dir = |j: usize| if j == ONE_WAY_COL { 1 } else { 0 };
    let mut add = |a: Option<NodeId>, b: Option<NodeId>, dir: i32, link: Link| {
        if let (Some(a), Some(b)) = (a, b) {
            if dir >= 0 {
                net.add_link(a, b, link.clone());
            }
            if dir <= 0 {
                net.add_link(b, a, link);
            }
        }
    };
    for i in 0..rows {
        for j in 0..cols {
            let here = id[i * cols + j];
            if j + 1 < cols {
                add(here, id[i * cols + j + 1], row_dir(i), make(dx, arterial_row(i)));
            }
            if i + 1 < rows {
                add(here, id[(i + 1) * cols + j], col_dir(j), make(dy, arterial_col(j)));
            }
        }
    }
    net
}
