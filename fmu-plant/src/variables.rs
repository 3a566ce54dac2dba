//! The plant's variables, one declaration each (the interface contract of
//! docs/ARCHITECTURE.md): value references, `modelDescription.xml`, `fmi2Get*`/`fmi2Set*`
//! dispatch and the FMU-state field list follow from [`table`].

use crate::{IntegratorKind, Plant};
use flexrobot::params::SPECS;
use flexrobot::state::{COORDINATES, N_DOF, joint_deflection};
use fmi2_export::table::{Access, Decl, Depends, Table};
use fmi2_export::{identity, stored, stored_enum};
use model_description::{DefaultExperiment, ModelInfo};
use numerics::integrate::Tolerances;
use std::sync::OnceLock;

/// Integrator defaults: relative and absolute tolerance, RK4 step (the paper's 0.01 s).
pub const DEFAULT_RTOL: f64 = 1e-8;
/// Default absolute tolerance.
pub const DEFAULT_ATOL: f64 = 1e-10;
/// Default RK4 step in s (paper Sec. 5).
pub const DEFAULT_RK4_STEP: f64 = 0.01;

const DESCRIPTION: &str = "Planar space robot with fully flexible base, links and joints \
(Fu, Ai & Chen, Appl. Sci. 2021, 11, 11685, Sec. 2): floating base with fixed system centre \
of mass and an elastic base spring, two Euler-Bernoulli links with 2 assumed modes each, two \
Spong flexible joints with motor rotors";

const RTOL: &str = "relative tolerance of DormandPrince45 (overridden by fmi2SetupExperiment's \
tolerance when defined)";
const ATOL: &str = "absolute tolerance of DormandPrince45 (in each state's unit)";
const RK4_STEP: &str = "maximum step of the fixed-step RK4 integrator (each communication step \
is split into equal substeps no longer than this)";

/// The torque inputs, held over a communication step: (name, description).
pub(crate) const INPUTS: [(&str, &str); 6] = [
    ("tau0", "base attitude control torque"),
    ("tau_m1", "motor 1 torque"),
    ("tau_m2", "motor 2 torque"),
    ("d0", "external disturbance torque on the base attitude q0"),
    ("d1", "external disturbance torque on motor rotor 1"),
    ("d2", "external disturbance torque on motor rotor 2"),
];

/// The joint deflections σ = q_m − q_j (Eq. (11)) and their rates, with what they
/// depend on: (name, unit, description, the states they are computed from).
pub(crate) const DEFLECTIONS: [(&str, &str, &str, [&str; 2]); 4] = [
    (
        "sigma1",
        "rad",
        "joint 1 deflection qm1 - q1",
        ["q1", "qm1"],
    ),
    (
        "sigma2",
        "rad",
        "joint 2 deflection qm2 - q2",
        ["q2", "qm2"],
    ),
    (
        "sigma1_dot",
        "rad/s",
        "rate of the joint 1 deflection",
        ["q1_dot", "qm1_dot"],
    ),
    (
        "sigma2_dot",
        "rad/s",
        "rate of the joint 2 deflection",
        ["q2_dot", "qm2_dot"],
    ),
];

fn declare() -> Table<Plant> {
    let mut t = Table::<Plant>::new(identity!(
        "FlexibleSpaceRobot",
        DESCRIPTION,
        model_exchange: true,
        directional_derivatives: true,
        DefaultExperiment::new(0.0, 10.0, DEFAULT_RTOL, 1e-3),
    ));
    // The 20 states [x, q_m, ẋ, q̇_m] (Eq. (9)–(11)), settable before initialisation.
    t.reals(
        COORDINATES
            .iter()
            .map(|c| Decl::state(c.name, c.units[0], c.descriptions[0]).depends(Depends::Itself)),
        stored!(|p, i| p.y[i]),
    );
    t.reals(
        COORDINATES
            .iter()
            .map(|c| Decl::state(c.rate, c.units[1], c.descriptions[1]).depends(Depends::Itself)),
        stored!(|p, i| p.y[N_DOF + i]),
    );
    // The derivatives of the coordinates, der(q_b) … der(qm2): each equal to its rate
    // state, but a variable of its own with initial="calculated", as every entry of
    // <Derivatives> must be for fmusim (docs/CONFORMANCE.md, section 8). Bit for bit the
    // first ten entries of fmi2GetDerivatives.
    t.reals(
        COORDINATES.iter().map(|c| {
            Decl::local(c.der, c.units[1], c.descriptions[3])
                .derivative_of(c.name)
                .depends(Depends::On(vec![c.rate]))
        }),
        Access::Computed(|p, _, i| Ok(p.y[N_DOF + i])),
    );
    t.reals(
        COORDINATES.iter().map(|c| {
            Decl::local(c.accel, c.units[2], c.descriptions[2])
                .derivative_of(c.rate)
                .depends(Depends::StatesAndInputs)
        }),
        Access::Computed(|p, _, i| Ok(p.derivative()?[N_DOF + i])),
    );
    t.reals(
        DEFLECTIONS.map(|(name, unit, d, of)| {
            Decl::output(name, unit, d).depends(Depends::On(of.to_vec()))
        }),
        Access::Computed(|p, _, i| {
            let (sigma, sigma_dot) = joint_deflection(&p.y);
            Ok([sigma, sigma_dot].as_flattened()[i])
        }),
    );
    let energy = Decl::output("energy", "J", "total mechanical energy (kinetic + elastic)");
    t.real(
        energy.depends(Depends::States),
        Access::Computed(|p, _, _| Ok(p.robot()?.energy(&p.y))),
    );
    t.reals(
        INPUTS.map(|(name, d)| Decl::input(name, "N.m", d)),
        stored!(|p, i| p.inputs[i]),
    );
    t.reals(
        SPECS.map(|s| Decl::parameter(s.name, s.unit, s.description).positive()),
        stored!(|p, i| p.params[i]),
    );
    t.real(
        Decl::parameter("rtol", "", RTOL).min(Tolerances::MIN_RTOL),
        stored!(|p, _| p.rtol),
    );
    t.real(
        Decl::parameter("atol", "", ATOL).positive(),
        stored!(|p, _| p.atol),
    );
    t.real(
        Decl::parameter("rk4_step", "s", RK4_STEP).positive(),
        stored!(|p, _| p.rk4_step),
    );
    t.enumeration(
        Decl::parameter("integrator", "", "integration method of fmi2DoStep"),
        "Integrator",
        IntegratorKind::ALL.map(|m| (m.name(), i32::from(m), m.description())),
        stored_enum!(|p| p.integrator),
    );
    t.finish()
}

/// The plant's variables.
pub fn table() -> &'static Table<Plant> {
    static TABLE: OnceLock<Table<Plant>> = OnceLock::new();
    TABLE.get_or_init(declare)
}

/// The plant's identity and interface.
pub fn info() -> &'static ModelInfo {
    table().info()
}
