//! The controller's variable table (DESIGN.md interface contract): inputs carry the
//! plant's output names, outputs the plant's input names.

use flexrobot::controller::ControllerGains;
use flexrobot::params::SPECS;
use flexrobot::state::{COORDINATES, N_STATES};
use model_description::{
    DefaultExperiment, Dependencies, EnumerationType, Initial, ModelInfo, ModelStructure, Unknown,
    Variable,
};
use std::sync::OnceLock;

/// Value references (Real unless noted); blocks are contiguous.
pub mod vr {
    /// The plant's 20 states (inputs), in state order.
    pub const STATE: u32 = 0;
    /// ref_q0..2, then ref_q0_dot..2, then ref_q0_ddot..2 (inputs).
    pub const REF: u32 = 20;
    /// tau0, tau_m1, tau_m2 (outputs).
    pub const TAU: u32 = 30;
    /// qd0..2, e0..2, qh0..2, s0..2, force0..2 (outputs), blocks of 3.
    pub const DIAGNOSTICS: u32 = 33;
    /// eh0..2, eh0_dot..2: the hybrid-trajectory generator's states (locals).
    pub const HYBRID: u32 = 50;
    /// nominal_* model parameters in `flexrobot::params::SPECS` order.
    pub const NOMINAL: u32 = 60;
    /// Real gains in [`super::REAL_GAINS`] order.
    pub const GAIN: u32 = 80;
    /// T_fixed (calculatedParameter).
    pub const T_FIXED: u32 = 110;
    /// Integer (Enumeration `Mode`).
    pub const MODE: u32 = 0;
    /// Integer (Enumeration `Trajectory`).
    pub const TRAJECTORY: u32 = 1;
    /// Integers m1 n1 p1 q1 m2 n2 p2 q2 (the odd exponents).
    pub const EXPONENT: u32 = 2;
    /// Boolean: start the hybrid trajectory on the measured state.
    pub const EH_FROM_STATE: u32 = 0;
}

/// Diagnostic output blocks: (name prefix, unit, description).
pub const DIAGNOSTICS: [(&str, &str, &str); 5] = [
    ("qd", "rad", "desired trajectory q_d"),
    ("e", "rad", "tracking error e = q - q_d"),
    (
        "qh",
        "rad",
        "reference of the sliding mode: hybrid trajectory q_h (q_d for the -NV laws)",
    ),
    ("s", "rad/s", "sliding variable on e_r = q - q_h"),
    (
        "force",
        "rad/s2",
        "virtual force F of Eq. (42) (0 for the -NV laws)",
    ),
];

/// Names of the diagnostic outputs (`qd0` … `force2`), in value-reference order.
pub const DIAGNOSTIC_NAMES: [&str; 15] = [
    "qd0", "qd1", "qd2", "e0", "e1", "e2", "qh0", "qh1", "qh2", "s0", "s1", "s2", "force0",
    "force1", "force2",
];

/// Reference-trajectory inputs, in value-reference order.
pub const REF_NAMES: [&str; 9] = [
    "ref_q0",
    "ref_q1",
    "ref_q2",
    "ref_q0_dot",
    "ref_q1_dot",
    "ref_q2_dot",
    "ref_q0_ddot",
    "ref_q1_ddot",
    "ref_q2_ddot",
];

/// Hybrid-generator states, in value-reference order.
pub const HYBRID_NAMES: [&str; 6] = ["eh0", "eh1", "eh2", "eh0_dot", "eh1_dot", "eh2_dot"];

/// Names of the nominal parameters (`nominal_` + the plant's names).
pub const NOMINAL_NAMES: [&str; 14] = [
    "nominal_l0",
    "nominal_m0",
    "nominal_J0",
    "nominal_k_b",
    "nominal_rho1",
    "nominal_rho2",
    "nominal_l1",
    "nominal_l2",
    "nominal_EI1",
    "nominal_EI2",
    "nominal_Jm1",
    "nominal_Jm2",
    "nominal_km1",
    "nominal_km2",
];

/// A Real gain: name, unit, description.
pub type GainSpec = (&'static str, &'static str, &'static str);

/// The Real gains, in `vr::GAIN` order; values via [`gains_to_array`] / [`gains_from_array`].
pub const REAL_GAINS: [GainSpec; 26] = [
    (
        "gamma1",
        "",
        "fixed-time sliding surface gain gamma1, Eq. (25)",
    ),
    (
        "beta1",
        "",
        "fixed-time sliding surface gain beta1, Eq. (25)",
    ),
    (
        "gamma2",
        "",
        "fixed-time reaching-law gain gamma2, Eq. (26)",
    ),
    ("beta2", "", "fixed-time reaching-law gain beta2, Eq. (26)"),
    (
        "e_floor",
        "rad",
        "lower bound on |e_r| in the singular term |e_r|^(a2-1) de_r/dt of Eq. (38)",
    ),
    ("lambda", "1/s", "ISM sliding surface s = de/dt + lambda e"),
    (
        "epsilon",
        "rad/s2",
        "ISM switching gain: d s/dt = -epsilon sat(s/boundary_layer)",
    ),
    (
        "boundary_layer",
        "rad/s",
        "ISM boundary-layer width (0: the pure sgn of the paper)",
    ),
    (
        "kc1",
        "",
        "flexible compensation K_c = diag(kc1, kc2), Eq. (12)",
    ),
    (
        "kc2",
        "",
        "flexible compensation K_c = diag(kc1, kc2), Eq. (12)",
    ),
    (
        "k1_0",
        "1/s",
        "hybrid generator damping K1 (base), Eq. (36)",
    ),
    (
        "k1_1",
        "1/s",
        "hybrid generator damping K1 (joint 1), Eq. (36)",
    ),
    (
        "k1_2",
        "1/s",
        "hybrid generator damping K1 (joint 2), Eq. (36)",
    ),
    (
        "k2_0",
        "1/s2",
        "hybrid generator stiffness K2 (base), Eq. (36)",
    ),
    (
        "k2_1",
        "1/s2",
        "hybrid generator stiffness K2 (joint 1), Eq. (36)",
    ),
    (
        "k2_2",
        "1/s2",
        "hybrid generator stiffness K2 (joint 2), Eq. (36)",
    ),
    (
        "qs_delta",
        "",
        "virtual-force LQR weight Q_s on the link modes delta, Eq. (42)",
    ),
    (
        "qs_e",
        "",
        "virtual-force LQR weight Q_s on the tracking errors e",
    ),
    (
        "qs_delta_dot",
        "",
        "virtual-force LQR weight Q_s on the modal rates",
    ),
    (
        "qs_e_dot",
        "",
        "virtual-force LQR weight Q_s on the error rates",
    ),
    ("rs", "", "virtual-force LQR weight R_s = rs I"),
    (
        "qf_qb",
        "",
        "fast LQR weight Q_f on the base deformation q_b, Eq. (43)",
    ),
    ("qf_qb_dot", "", "fast LQR weight Q_f on its rate"),
    (
        "qf_sigma",
        "",
        "fast LQR weight Q_f on the joint deflections from their slow values",
    ),
    (
        "qf_sigma_dot",
        "",
        "fast LQR weight Q_f on the joint deflection rates",
    ),
    ("rf", "", "fast LQR weight R_f = rf I"),
];

/// The Integer exponents m1 n1 p1 q1 m2 n2 p2 q2 of the paper, named `exp_*` (`q1`, `q2`
/// are the joint angles): positive odd, a1 = m1/n1, a2 = p1/q1, a3 = m2/n2, a4 = p2/q2.
pub const EXPONENT_NAMES: [&str; 8] = [
    "exp_m1", "exp_n1", "exp_p1", "exp_q1", "exp_m2", "exp_n2", "exp_p2", "exp_q2",
];

/// Real gains in [`REAL_GAINS`] order.
pub fn gains_to_array(g: &ControllerGains) -> [f64; 26] {
    let f = &g.fixed_time;
    let s = &g.sliding;
    [
        f.gamma1,
        f.beta1,
        f.gamma2,
        f.beta2,
        f.e_floor,
        s.lambda,
        s.epsilon,
        s.boundary_layer,
        g.kc[0],
        g.kc[1],
        g.k1[0],
        g.k1[1],
        g.k1[2],
        g.k2[0],
        g.k2[1],
        g.k2[2],
        g.qs[0],
        g.qs[1],
        g.qs[2],
        g.qs[3],
        g.rs,
        g.qf[0],
        g.qf[1],
        g.qf[2],
        g.qf[3],
        g.rf,
    ]
}

/// The odd exponents in [`EXPONENT_NAMES`] order.
pub fn exponents_to_array(g: &ControllerGains) -> [i32; 8] {
    let f = &g.fixed_time;
    [
        f.a1.num, f.a1.den, f.a2.num, f.a2.den, f.a3.num, f.a3.den, f.a4.num, f.a4.den,
    ]
}

/// Gains from the Real and Integer parameter arrays.
pub fn gains_from_array(v: &[f64; 26], n: &[i32; 8]) -> ControllerGains {
    use flexrobot::control::{FixedTimeGains, OddRatio, SlidingGains};
    let r = |num, den| OddRatio { num, den };
    ControllerGains {
        fixed_time: FixedTimeGains {
            gamma1: v[0],
            beta1: v[1],
            gamma2: v[2],
            beta2: v[3],
            e_floor: v[4],
            a1: r(n[0], n[1]),
            a2: r(n[2], n[3]),
            a3: r(n[4], n[5]),
            a4: r(n[6], n[7]),
        },
        sliding: SlidingGains {
            lambda: v[5],
            epsilon: v[6],
            boundary_layer: v[7],
        },
        kc: [v[8], v[9]],
        k1: [v[10], v[11], v[12]],
        k2: [v[13], v[14], v[15]],
        qs: [v[16], v[17], v[18], v[19]],
        rs: v[20],
        qf: [v[21], v[22], v[23], v[24]],
        rf: v[25],
        ..ControllerGains::default()
    }
}

/// `Mode` enumeration values.
pub const MODES: [(&str, i32, &str); 4] = [
    (
        "IFSM",
        1,
        "fixed-time sliding mode on the hybrid trajectory + fast LQR + flexible compensation (the paper's IFSM)",
    ),
    (
        "IFSM_NV",
        2,
        "fixed-time sliding mode on q_d, no vibration suppression",
    ),
    (
        "ISM",
        3,
        "conventional sliding mode (s = de/dt + lambda e) on the hybrid trajectory + fast LQR",
    ),
    (
        "ISM_NV",
        4,
        "conventional sliding mode on q_d, no vibration suppression",
    ),
];

/// `Trajectory` enumeration values.
pub const TRAJECTORIES: [(&str, i32, &str); 2] = [
    (
        "Paper",
        1,
        "q_d0 = cos(pi t/5) - 1, q_d1 = sin(pi t/5), q_d2 = cos(pi t/5) (Sec. 5)",
    ),
    (
        "Inputs",
        2,
        "q_d and its first and second derivatives from the ref_* inputs",
    ),
];

static ENUMERATIONS: [EnumerationType; 2] = [
    EnumerationType {
        name: "Mode",
        items: &MODES,
    },
    EnumerationType {
        name: "Trajectory",
        items: &TRAJECTORIES,
    },
];

fn table() -> Vec<Variable> {
    use Initial::Calculated;
    let defaults = ControllerGains::default();
    let mut v = Vec::new();
    let y0 = flexrobot::state::initial_state();
    for (i, c) in (0u32..).zip(&COORDINATES) {
        let d = "measured plant state (wire to the plant output of the same name)";
        v.push(
            Variable::real(c.name, vr::STATE + i, d)
                .input()
                .with_unit(c.units[0])
                .with_start(y0[i as usize]),
        );
    }
    for (i, c) in (0u32..).zip(&COORDINATES) {
        let d = "measured plant state rate (wire to the plant output of the same name)";
        v.push(
            Variable::real(c.rate, vr::STATE + 10 + i, d)
                .input()
                .with_unit(c.units[1])
                .with_start(0.0),
        );
    }
    let ref_units = ["rad", "rad/s", "rad/s2"];
    for (i, name) in (0u32..).zip(&REF_NAMES) {
        let d = "desired trajectory (used when trajectory = Inputs)";
        v.push(
            Variable::real(name, vr::REF + i, d)
                .input()
                .with_unit(ref_units[(i / 3) as usize])
                .with_start(0.0),
        );
    }
    let taus = [
        ("tau0", "base attitude torque"),
        ("tau_m1", "motor 1 torque"),
        ("tau_m2", "motor 2 torque"),
    ];
    for (i, (name, d)) in (0u32..).zip(&taus) {
        v.push(
            Variable::real(name, vr::TAU + i, d)
                .output(Calculated)
                .with_unit("N.m"),
        );
    }
    for (i, name) in (0u32..).zip(&DIAGNOSTIC_NAMES) {
        let (_, unit, d) = DIAGNOSTICS[(i / 3) as usize];
        v.push(
            Variable::real(name, vr::DIAGNOSTICS + i, d)
                .output(Calculated)
                .with_unit(unit),
        );
    }
    for (i, name) in (0u32..).zip(&HYBRID_NAMES) {
        let d = "hybrid-trajectory generator state e_h = q_h - q_d and its rate, Eq. (36)";
        let unit = if i < 3 { "rad" } else { "rad/s" };
        v.push(
            Variable::real(name, vr::HYBRID + i, d)
                .calculated()
                .with_unit(unit),
        );
    }
    for (i, (name, s)) in (0u32..).zip(NOMINAL_NAMES.iter().zip(&SPECS)) {
        v.push(
            Variable::real(name, vr::NOMINAL + i, s.description)
                .parameter()
                .with_unit(s.unit)
                .with_start(s.default),
        );
    }
    for (i, ((name, unit, d), start)) in
        (0u32..).zip(REAL_GAINS.iter().zip(gains_to_array(&defaults)))
    {
        v.push(
            Variable::real(name, vr::GAIN + i, d)
                .parameter()
                .with_unit(unit)
                .with_start(start),
        );
    }
    let t_fixed = "fixed-time convergence bound of Eq. (35) for the fixed-time gains";
    v.push(
        Variable::real("T_fixed", vr::T_FIXED, t_fixed)
            .calculated_parameter()
            .with_unit("s"),
    );
    v.push(Variable::enumeration_parameter(
        "mode",
        vr::MODE,
        "Mode",
        1,
        "control law",
    ));
    v.push(Variable::enumeration_parameter(
        "trajectory",
        vr::TRAJECTORY,
        "Trajectory",
        1,
        "desired trajectory",
    ));
    for (i, (name, start)) in (0u32..).zip(EXPONENT_NAMES.iter().zip(exponents_to_array(&defaults)))
    {
        let d = "positive odd integer of the fixed-time exponents a1 = m1/n1, a2 = p1/q1, a3 = m2/n2, a4 = p2/q2";
        v.push(Variable::integer_parameter(
            name,
            vr::EXPONENT + i,
            start,
            d,
        ));
    }
    let d = "start the hybrid trajectory on the measured state (e_h(0) = e(0)); false: on q_d (e_h(0) = 0)";
    v.push(Variable::boolean_parameter(
        "eh_from_state",
        vr::EH_FROM_STATE,
        true,
        d,
    ));
    v
}

fn structure() -> ModelStructure {
    let states: Vec<u32> = (0..N_STATES as u32).collect();
    let refs: Vec<u32> = (0..9).map(|i| vr::REF + i).collect();
    let all: Vec<u32> = states.iter().chain(&refs).copied().collect();
    let mut outputs = Vec::new();
    for i in 0..3 {
        outputs.push(Unknown {
            vr: vr::TAU + i,
            dependencies: Dependencies::On(all.clone()),
        });
    }
    for i in 0..15u32 {
        // q_d depends on the ref inputs only; everything else on the measured state too.
        let deps = if i < 3 {
            vec![vr::REF + i]
        } else {
            all.clone()
        };
        outputs.push(Unknown {
            vr: vr::DIAGNOSTICS + i,
            dependencies: Dependencies::On(deps),
        });
    }
    let mut initial_unknowns: Vec<Unknown> = outputs
        .iter()
        .map(|u| Unknown {
            vr: u.vr,
            dependencies: Dependencies::All,
        })
        .collect();
    initial_unknowns.push(Unknown {
        vr: vr::T_FIXED,
        dependencies: Dependencies::All,
    });
    ModelStructure {
        outputs,
        derivatives: Vec::new(),
        initial_unknowns,
    }
}

/// The controller's identity and interface.
pub fn info() -> &'static ModelInfo {
    static VARIABLES: OnceLock<Vec<Variable>> = OnceLock::new();
    static INFO: OnceLock<ModelInfo> = OnceLock::new();
    INFO.get_or_init(|| ModelInfo {
        model_name: "IfsmController",
        model_identifier: "IfsmController",
        description: "Integrated fixed-time sliding-mode controller (IFSM) of Fu, Ai & Chen (Appl. Sci. 2021, 11, 11685, Sec. 3-4) for the fully flexible space robot, with the comparison laws IFSM-NV, ISM and ISM-NV of Sec. 5",
        author: "FlexibleSpaceRobot developers",
        version: env!("CARGO_PKG_VERSION"),
        license: "MIT OR Apache-2.0",
        model_exchange: false,
        n_states: 0,
        n_event_indicators: 0,
        variables: VARIABLES.get_or_init(table).as_slice(),
        enumerations: &ENUMERATIONS,
        structure: structure(),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 10.0, tolerance: 1e-8, step_size: 1e-3 },
    })
}
