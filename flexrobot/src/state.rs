//! Generalised coordinates and the 20-element state vector (paper Eq. (9)–(11)).
//!
//! Layout: `y = [x, q_m, ẋ, q̇_m]` with `x = [q_b, q0, q1, q2, δ11, δ12, δ21, δ22]`
//! (the 8 coordinates of the mass matrix D) and `q_m = [q_m1, q_m2]`.

use nalgebra::{SMatrix, SVector};

/// Coordinates of the mass matrix D: q_b, q0, q1, q2 and the four modal coordinates.
pub const N_X: usize = 8;
/// Degrees of freedom: the 8 of D plus the two motor rotors.
pub const N_DOF: usize = 10;
/// Continuous states: positions and velocities of every degree of freedom.
pub const N_STATES: usize = 2 * N_DOF;

/// Index of q_b (base elastic deformation) in x.
pub const QB: usize = 0;
/// Index of q0 (base attitude) in x.
pub const Q0: usize = 1;
/// Index of q1 (joint 1 angle, link 1 relative to the base) in x.
pub const Q1: usize = 2;
/// Index of q2 (joint 2 angle, link 2 relative to link 1) in x.
pub const Q2: usize = 3;
/// Index of δ11 in x; δ12, δ21, δ22 follow.
pub const DELTA: usize = 4;
/// Index of q_m1 in the state; q_m2 follows.
pub const QM: usize = N_X;

/// The full state `[x, q_m, ẋ, q̇_m]`.
pub type State = SVector<f64, N_STATES>;
/// 8-vector over the coordinates x of D.
pub type Vec8 = SVector<f64, N_X>;
/// 8×8 matrix over the coordinates x of D.
pub type Mat8 = SMatrix<f64, N_X, N_X>;

/// x and ẋ of a state.
pub fn split(y: &State) -> (Vec8, Vec8) {
    (
        y.fixed_rows::<N_X>(0).into_owned(),
        y.fixed_rows::<N_X>(N_DOF).into_owned(),
    )
}

/// Name, unit, description and the paper's initial value (Sec. 5) of one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoordinateSpec {
    /// Interface name of the coordinate.
    pub name: &'static str,
    /// Interface name of its rate (`<name>_dot`).
    pub rate: &'static str,
    /// Name of the coordinate's derivative (`der(<name>)`, the FMI convention): a
    /// variable of its own, equal to the rate, so that every state derivative is
    /// `initial="calculated"` (docs/CONFORMANCE.md, section 8).
    pub der: &'static str,
    /// Name of the rate's derivative (`der(<name>_dot)`, the FMI convention).
    pub accel: &'static str,
    /// Units of the coordinate, its rate and its acceleration.
    pub units: [&'static str; 3],
    /// What the coordinate, its rate, its acceleration and its derivative (`der`) are.
    pub descriptions: [&'static str; 4],
    /// Initial value of the paper's scenario (Sec. 5); all velocities start at 0.
    pub initial: f64,
}

macro_rules! coordinate {
    ($name:literal, $unit:literal, $description:literal, $initial:expr) => {
        CoordinateSpec {
            name: $name,
            rate: concat!($name, "_dot"),
            der: concat!("der(", $name, ")"),
            accel: concat!("der(", $name, "_dot)"),
            units: [$unit, concat!($unit, "/s"), concat!($unit, "/s2")],
            descriptions: [
                $description,
                concat!("rate of the ", $description),
                concat!("acceleration of the ", $description),
                concat!(
                    "time derivative of ",
                    $name,
                    ", equal to the state ",
                    $name,
                    "_dot"
                ),
            ],
            initial: $initial,
        }
    };
}

/// The ten coordinates in state order.
pub const COORDINATES: [CoordinateSpec; N_DOF] = [
    coordinate!(
        "q_b",
        "m",
        "base elastic deformation at the base-link-1 hinge, along the base axis",
        0.0
    ),
    coordinate!("q0", "rad", "base attitude angle", 0.5),
    coordinate!(
        "q1",
        "rad",
        "joint 1 angle (link B1 relative to the base axis)",
        0.3
    ),
    coordinate!(
        "q2",
        "rad",
        "joint 2 angle (link B2 relative to link B1)",
        0.9
    ),
    coordinate!(
        "delta11",
        "m",
        "modal coordinate of link B1, mode 1 (phi = sin(pi x/l1))",
        0.0
    ),
    coordinate!(
        "delta12",
        "m",
        "modal coordinate of link B1, mode 2 (phi = sin(2 pi x/l1))",
        0.0
    ),
    coordinate!(
        "delta21",
        "m",
        "modal coordinate of link B2, mode 1 (phi = sin(pi x/l2))",
        0.0
    ),
    coordinate!(
        "delta22",
        "m",
        "modal coordinate of link B2, mode 2 (phi = sin(2 pi x/l2))",
        0.0
    ),
    coordinate!(
        "qm1",
        "rad",
        "motor rotor 1 angle (same reference as q1)",
        0.3
    ),
    coordinate!(
        "qm2",
        "rad",
        "motor rotor 2 angle (same reference as q2)",
        0.9
    ),
];

/// The paper's initial configuration (Sec. 5): q = [0.5, 0.3, 0.9] rad, q_m = [0.3, 0.9] rad,
/// everything else zero.
pub fn initial_state() -> State {
    let mut y = State::zeros();
    for (i, c) in COORDINATES.iter().enumerate() {
        y[i] = c.initial;
    }
    y
}

/// Joint deflections σ = q_m − q_j (Eq. (11)) and their rates.
pub fn joint_deflection(y: &State) -> ([f64; 2], [f64; 2]) {
    let s = |k: usize, off: usize| y[off + QM + k] - y[off + Q1 + k];
    ([s(0, 0), s(1, 0)], [s(0, N_DOF), s(1, N_DOF)])
}
