//! The controller's variables, one declaration each: inputs carry the plant's output
//! names, outputs the plant's input names (docs/ARCHITECTURE.md, the interface
//! contract). Value references, `modelDescription.xml`, dispatch and the FMU-state field
//! list follow from [`table`].

use crate::{IfsmController, ModeItem, Trajectory};
use flexrobot::params::SPECS;
use flexrobot::state::{COORDINATES, N_DOF};
use fmi2_export::table::{Access, Decl, Depends, Table, TableBuilder};
use fmi2_export::{identity, stored, stored_enum};
use model_description::{DefaultExperiment, ModelInfo};
use std::sync::OnceLock;

const DESCRIPTION: &str = "Integrated fixed-time sliding-mode controller (IFSM) of Fu, Ai & \
Chen (Appl. Sci. 2021, 11, 11685, Sec. 3-4) for the fully flexible space robot, with the \
comparison laws IFSM-NV, ISM and ISM-NV of Sec. 5";

const MEASURED: &str = "measured plant state (wire to the plant output of the same name)";
const MEASURED_RATE: &str = "measured plant state rate (wire to the plant output of the same name)";
const REFERENCE: &str = "desired trajectory (used when trajectory = Inputs)";
const HYBRID: &str = "hybrid-trajectory generator state e_h = q_h - q_d and its rate, Eq. (36)";
const T_FIXED: &str = "fixed-time convergence bound of Eq. (35) for the fixed-time gains";
const SAMPLE_TIME: &str = "the hold of the command the law allows for (it is evaluated half a \
    hold ahead): 0 = the host's step, that of the last fmi2DoStep (none before the first)";
const MAX_STEP: &str = "the largest communication step (and sample_time) the design holds: \
    3 pi / 4 over the fastest natural frequency of the nominal model at the design \
    configuration; fmi2DoStep refuses a larger step";
const EXPONENT: &str = "positive odd integer of the fixed-time exponents a1 = m1/n1, a2 = \
p1/q1, a3 = m2/n2, a4 = p2/q2";
const EH_FROM_STATE: &str = "start the hybrid trajectory on the measured state (e_h(0) = \
e(0)); false: on q_d (e_h(0) = 0)";
const ELASTIC_COMPENSATION: &str = "share kappa in [0, 1] of the links' elastic force \
-R12 R22^-1 K_delta delta compensated in n0 (1: the paper's c1, Eq. (18); docs/CONTROLLER.md)";
const REANCHOR: &str = "the hybrid trajectory restarts on the measured state where some |q_i - \
q_h,i| exceeds this (0: never), so that a master's start-up values do not stay in it";
const TAU_MAX: &str = "actuator limit: the torque is clamped to +-tau_max (0: no limit)";
const DESIGN: &str = "configuration (q0, q1, q2; everything else at rest) at which both LQR \
gains are designed, Eq. (41), (19); by default the plant's start configuration";
const QH: &str = "reference of the sliding mode: hybrid trajectory q_h (q_d for the -NV laws)";

/// The torque outputs: (name, description).
const TORQUES: [(&str, &str); 3] = [
    ("tau0", "base attitude torque"),
    ("tau_m1", "motor 1 torque"),
    ("tau_m2", "motor 2 torque"),
];

/// The reference inputs q_d, q̇_d, q̈_d (trajectory = Inputs), in blocks of three.
const REF: [[&str; 3]; 3] = [
    ["ref_q0", "ref_q1", "ref_q2"],
    ["ref_q0_dot", "ref_q1_dot", "ref_q2_dot"],
    ["ref_q0_ddot", "ref_q1_ddot", "ref_q2_ddot"],
];

/// Decls of the three components of a vector quantity.
fn triple(
    names: [&'static str; 3],
    unit: &'static str,
    decl: fn(&'static str, &'static str, &'static str) -> Decl,
    description: &'static str,
) -> [Decl; 3] {
    names.map(|n| decl(n, unit, description))
}

/// The diagnostic outputs (blocks of three, computed from the command at t).
fn diagnostics(t: &mut TableBuilder<IfsmController>) {
    let out =
        |names, unit, d| triple(names, unit, Decl::output, d).map(|o| o.depends(Depends::Inputs));
    let desired = ["qd0", "qd1", "qd2"].map(|n| Decl::output(n, "rad", "desired trajectory q_d"));
    t.reals(
        desired
            .into_iter()
            .zip(REF[0])
            .map(|(d, r)| d.depends(Depends::On(vec![r]))),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.q_desired[i])),
    );
    t.reals(
        out(["e0", "e1", "e2"], "rad", "tracking error e = q - q_d"),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.e[i])),
    );
    t.reals(
        out(["qh0", "qh1", "qh2"], "rad", QH),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.qh[i])),
    );
    t.reals(
        out(
            ["s0", "s1", "s2"],
            "rad/s",
            "sliding variable on e_r = q - q_h",
        ),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.s[i])),
    );
    t.reals(
        out(
            ["force0", "force1", "force2"],
            "rad/s2",
            "virtual force F of Eq. (42) (0 for the -NV laws)",
        ),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.force[i])),
    );
}

/// The gains of the laws (`ControllerGains`), one parameter each, in the order of their
/// value references.
fn gains(t: &mut TableBuilder<IfsmController>) {
    sliding_gains(t);
    trajectory_gains(t);
    lqr_weights(t);
    limits_and_design(t);
}

/// The fixed-time laws' gains (Eq. (25), (26), (38)) and the ISM's.
fn sliding_gains(t: &mut TableBuilder<IfsmController>) {
    t.real(
        Decl::parameter(
            "gamma1",
            "",
            "fixed-time sliding surface gain gamma1, Eq. (25)",
        )
        .positive(),
        stored!(|c, _| c.gains.fixed_time.gamma1),
    );
    t.real(
        Decl::parameter(
            "beta1",
            "",
            "fixed-time sliding surface gain beta1, Eq. (25)",
        )
        .positive(),
        stored!(|c, _| c.gains.fixed_time.beta1),
    );
    t.real(
        Decl::parameter(
            "gamma2",
            "",
            "fixed-time reaching-law gain gamma2, Eq. (26)",
        )
        .positive(),
        stored!(|c, _| c.gains.fixed_time.gamma2),
    );
    t.real(
        Decl::parameter("beta2", "", "fixed-time reaching-law gain beta2, Eq. (26)").positive(),
        stored!(|c, _| c.gains.fixed_time.beta2),
    );
    t.real(
        Decl::parameter(
            "e_floor",
            "rad",
            "lower bound on |e_r| in the singular term |e_r|^(a2-1) de_r/dt of Eq. (38)",
        )
        .positive(),
        stored!(|c, _| c.gains.fixed_time.e_floor),
    );
    t.real(
        Decl::parameter("lambda", "1/s", "ISM sliding surface s = de/dt + lambda e").positive(),
        stored!(|c, _| c.gains.sliding.lambda),
    );
    t.real(
        Decl::parameter(
            "epsilon",
            "rad/s2",
            "ISM switching gain: d s/dt = -epsilon sat(s/boundary_layer)",
        )
        .positive(),
        stored!(|c, _| c.gains.sliding.epsilon),
    );
    t.real(
        Decl::parameter(
            "boundary_layer",
            "rad/s",
            "ISM boundary-layer width (0: the pure sgn of the paper)",
        )
        .non_negative(),
        stored!(|c, _| c.gains.sliding.boundary_layer),
    );
}

/// The flexible compensation K_c (Eq. (12)) and the hybrid generator's K1, K2 (Eq. (36)).
fn trajectory_gains(t: &mut TableBuilder<IfsmController>) {
    let kc = "flexible compensation K_c = diag(kc1, kc2), Eq. (12)";
    t.reals(
        ["kc1", "kc2"].map(|n| Decl::parameter(n, "", kc).positive()),
        stored!(|c, i| c.gains.kc[i]),
    );
    t.reals(
        [
            ("k1_0", "hybrid generator damping K1 (base), Eq. (36)"),
            ("k1_1", "hybrid generator damping K1 (joint 1), Eq. (36)"),
            ("k1_2", "hybrid generator damping K1 (joint 2), Eq. (36)"),
        ]
        .map(|(n, d)| Decl::parameter(n, "1/s", d).positive()),
        stored!(|c, i| c.gains.k1[i]),
    );
    t.reals(
        [
            ("k2_0", "hybrid generator stiffness K2 (base), Eq. (36)"),
            ("k2_1", "hybrid generator stiffness K2 (joint 1), Eq. (36)"),
            ("k2_2", "hybrid generator stiffness K2 (joint 2), Eq. (36)"),
        ]
        .map(|(n, d)| Decl::parameter(n, "1/s2", d).positive()),
        stored!(|c, i| c.gains.k2[i]),
    );
}

/// The weights of the virtual-force LQR (Eq. (42)) and the fast LQR (Eq. (43)).
fn lqr_weights(t: &mut TableBuilder<IfsmController>) {
    t.reals(
        [
            (
                "qs_delta",
                "virtual-force LQR weight Q_s on the link modes delta, Eq. (42)",
            ),
            (
                "qs_e",
                "virtual-force LQR weight Q_s on the tracking errors e",
            ),
            (
                "qs_delta_dot",
                "virtual-force LQR weight Q_s on the modal rates",
            ),
            (
                "qs_e_dot",
                "virtual-force LQR weight Q_s on the error rates",
            ),
        ]
        .map(|(n, d)| Decl::parameter(n, "", d).non_negative()),
        stored!(|c, i| c.gains.qs[i]),
    );
    t.real(
        Decl::parameter("rs", "", "virtual-force LQR weight R_s = rs I").positive(),
        stored!(|c, _| c.gains.rs),
    );
    t.reals(
        [
            (
                "qf_qb",
                "fast LQR weight Q_f on the base deformation q_b, Eq. (43)",
            ),
            ("qf_qb_dot", "fast LQR weight Q_f on its rate"),
            (
                "qf_sigma",
                "fast LQR weight Q_f on the joint deflections from their slow values",
            ),
            (
                "qf_sigma_dot",
                "fast LQR weight Q_f on the joint deflection rates",
            ),
        ]
        .map(|(n, d)| Decl::parameter(n, "", d).non_negative()),
        stored!(|c, i| c.gains.qf[i]),
    );
    t.real(
        Decl::parameter("rf", "", "fast LQR weight R_f = rf I").positive(),
        stored!(|c, _| c.gains.rf),
    );
}

/// The robust elastic compensation, the re-anchoring threshold, the actuator limits and
/// the configuration the LQR gains are designed at.
fn limits_and_design(t: &mut TableBuilder<IfsmController>) {
    t.real(
        Decl::parameter("elastic_compensation", "", ELASTIC_COMPENSATION)
            .min(0.0)
            .max(1.0),
        stored!(|c, _| c.gains.elastic_compensation),
    );
    t.real(
        Decl::parameter("reanchor", "rad", REANCHOR).non_negative(),
        stored!(|c, _| c.gains.reanchor),
    );
    t.reals(
        ["tau_max0", "tau_max_m1", "tau_max_m2"]
            .map(|n| Decl::parameter(n, "N.m", TAU_MAX).non_negative()),
        stored!(|c, i| c.gains.tau_max[i]),
    );
    t.reals(
        ["design_q0", "design_q1", "design_q2"].map(|n| Decl::parameter(n, "rad", DESIGN)),
        stored!(|c, i| c.design.q[i]),
    );
}

/// The odd exponents of the fixed-time laws (the paper's m1 n1 p1 q1 m2 n2 p2 q2, named
/// `exp_*` because `q1`, `q2` are the joint angles): a1 = m1/n1, a2 = p1/q1, a3 = m2/n2,
/// a4 = p2/q2.
fn exponents(t: &mut TableBuilder<IfsmController>) {
    let pair =
        |names: [&'static str; 2]| names.map(|n| Decl::parameter(n, "", EXPONENT).positive_odd());
    t.integers(
        pair(["exp_m1", "exp_n1"]),
        stored!(|c, i| c.gains.fixed_time.a1[i]),
    );
    t.integers(
        pair(["exp_p1", "exp_q1"]),
        stored!(|c, i| c.gains.fixed_time.a2[i]),
    );
    t.integers(
        pair(["exp_m2", "exp_n2"]),
        stored!(|c, i| c.gains.fixed_time.a3[i]),
    );
    t.integers(
        pair(["exp_p2", "exp_q2"]),
        stored!(|c, i| c.gains.fixed_time.a4[i]),
    );
}

fn declare() -> Table<IfsmController> {
    let mut t = Table::<IfsmController>::new(identity!(
        "IfsmController",
        DESCRIPTION,
        model_exchange: false,
        directional_derivatives: false,
        DefaultExperiment::new(0.0, 10.0, 1e-8, 1e-3),
    ));
    t.reals(
        COORDINATES
            .iter()
            .map(|c| Decl::input(c.name, c.units[0], MEASURED)),
        stored!(|c, i| c.y[i]),
    );
    t.reals(
        COORDINATES
            .iter()
            .map(|c| Decl::input(c.rate, c.units[1], MEASURED_RATE)),
        stored!(|c, i| c.y[N_DOF + i]),
    );
    let [q, q_dot, q_ddot] = REF;
    t.reals(
        triple(q, "rad", Decl::input, REFERENCE),
        stored!(|c, i| c.reference.q[i]),
    );
    t.reals(
        triple(q_dot, "rad/s", Decl::input, REFERENCE),
        stored!(|c, i| c.reference.q_dot[i]),
    );
    t.reals(
        triple(q_ddot, "rad/s2", Decl::input, REFERENCE),
        stored!(|c, i| c.reference.q_ddot[i]),
    );
    t.reals(
        TORQUES.map(|(n, d)| Decl::output(n, "N.m", d).depends(Depends::Inputs)),
        Access::Computed(|c, ctx, i| Ok(c.command(ctx.time())?.torques()[i])),
    );
    diagnostics(&mut t);
    t.reals(
        triple(["eh0", "eh1", "eh2"], "rad", Decl::local, HYBRID)
            .into_iter()
            .chain(triple(
                ["eh0_dot", "eh1_dot", "eh2_dot"],
                "rad/s",
                Decl::local,
                HYBRID,
            )),
        Access::Computed(|c, ctx, i| Ok(c.z_now(ctx.time())[i])),
    );
    t.reals(
        SPECS.map(|s| Decl::parameter(nominal_name(s.name), s.unit, s.description).positive()),
        stored!(|c, i| c.nominal[i]),
    );
    gains(&mut t);
    t.real(
        Decl::calculated_parameter("T_fixed", "s", T_FIXED),
        Access::Computed(|c, _, _| c.t_fixed()),
    );
    t.real(
        Decl::parameter("sample_time", "s", SAMPLE_TIME).non_negative(),
        stored!(|c, _| c.sample_time),
    );
    t.real(
        Decl::calculated_parameter("max_step", "s", MAX_STEP),
        Access::Computed(|c, _, _| c.max_step()),
    );
    t.enumeration(
        Decl::parameter("mode", "", "control law"),
        "Mode",
        ModeItem::ALL.map(|m| (m.name(), i32::from(m), m.description())),
        stored_enum!(|c| c.mode),
    );
    t.enumeration(
        Decl::parameter("trajectory", "", "desired trajectory"),
        "Trajectory",
        Trajectory::ALL.map(|m| (m.name(), i32::from(m), m.description())),
        stored_enum!(|c| c.trajectory),
    );
    exponents(&mut t);
    t.boolean(
        Decl::parameter("eh_from_state", "", EH_FROM_STATE),
        stored!(|c, _| c.eh_from_state),
    );
    t.finish()
}

/// `nominal_` + the plant's parameter name: the controller's model of that parameter.
fn nominal_name(name: &str) -> &'static str {
    format!("nominal_{name}").leak()
}

/// The controller's variables.
pub fn table() -> &'static Table<IfsmController> {
    static TABLE: OnceLock<Table<IfsmController>> = OnceLock::new();
    TABLE.get_or_init(declare)
}

/// The controller's identity and interface.
pub fn info() -> &'static ModelInfo {
    table().info()
}
