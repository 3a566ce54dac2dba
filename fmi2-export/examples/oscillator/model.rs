//! A damped harmonic oscillator, m x'' + c x' + k x = F, as a complete example model:
//! two states (also outputs), parameters of every kind, an input, Model Exchange and
//! Co-Simulation (`do_step` integrates with a few RK4 or Euler substeps).
//!
//! It is also the fixture of `tests/abi.rs`, which includes this file.

use std::sync::LazyLock;

use fmi2_export::stored;
use fmi2_export::table::{Access, Decl, Depends, Identity, Table};
use fmi2_export::{Context, Model, ModelError, ModelResult};
use model_description::DefaultExperiment;

/// The variables, one row each (value references follow the order of declaration).
static TABLE: LazyLock<Table<Oscillator>> = LazyLock::new(|| {
    let mut t = Table::<Oscillator>::new(Identity {
        model_name: "Oscillator",
        model_identifier: "oscillator",
        description: "damped harmonic oscillator (fmi2-export example)",
        author: "fmi2-export",
        version: "1.0",
        license: "MIT OR Apache-2.0",
        model_exchange: true,
        directional_derivatives: false,
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            tolerance: 1e-6,
            step_size: 0.01,
        },
    });
    t.reals(
        [("x", "m", "position"), ("v", "m/s", "velocity")]
            .map(|(n, unit, d)| Decl::state(n, unit, d).depends(Depends::Itself)),
        stored!(|o, i| o.x[i]),
    );
    let der_x = Decl::local("der(x)", "m/s", "derivative of x").derivative_of("x");
    t.real(
        der_x.depends(Depends::On(vec!["v"])),
        Access::Computed(|o, _, _| Ok(o.x[1])),
    );
    let der_v = Decl::local("der(v)", "m/s2", "acceleration").derivative_of("v");
    t.real(
        der_v.depends(Depends::StatesAndInputs),
        Access::Computed(|o, _, _| Ok(o.rhs(o.x)[1])),
    );
    t.real(
        Decl::parameter("k", "N/m", "spring stiffness"),
        stored!(|o, _| o.k),
    );
    t.real(
        Decl::parameter("c", "N.s/m", "damping coefficient").tunable(),
        stored!(|o, _| o.c),
    );
    t.real(Decl::parameter("m", "kg", "mass"), stored!(|o, _| o.m));
    t.real(
        Decl::input("F", "N", "external force"),
        stored!(|o, _| o.force),
    );
    t.real(
        Decl::calculated_parameter("omega", "rad/s", "undamped natural frequency sqrt(k/m)"),
        Access::Computed(|o, _, _| Ok((o.k / o.m).sqrt())),
    );
    let x_max = Decl::parameter("x_max", "m", "position bound of the discard check");
    t.real(x_max.tunable(), stored!(|o, _| o.x_max));
    let substeps = Decl::parameter(
        "substeps",
        "",
        "integration substeps per communication step (>= 1)",
    );
    t.integers([substeps.tunable()], stored!(|o, _| o.substeps));
    t.enumeration(
        Decl::parameter("method", "", "integration method"),
        "Method",
        [
            ("Euler", 1, "explicit Euler"),
            ("RK4", 2, "classic Runge-Kutta, order 4"),
        ],
        stored!(|o, _| o.method),
    );
    let discard = Decl::parameter(
        "discard_beyond_x_max",
        "",
        "discard (terminate) a step that ends with |x| > x_max",
    );
    t.boolean(discard, stored!(|o, _| o.discard));
    t.finish()
});

/// The oscillator's complete state.
#[derive(Clone, Debug, PartialEq)]
pub struct Oscillator {
    x: [f64; 2],
    k: f64,
    c: f64,
    m: f64,
    force: f64,
    x_max: f64,
    substeps: i32,
    method: i32,
    discard: bool,
}

impl Default for Oscillator {
    fn default() -> Self {
        Self {
            x: [1.0, 0.0],
            k: 4.0,
            c: 0.1,
            m: 1.0,
            force: 0.0,
            x_max: 1e3,
            substeps: 4,
            method: 2,
            discard: true,
        }
    }
}

impl Oscillator {
    /// [x', v'] at state `x`.
    fn rhs(&self, x: [f64; 2]) -> [f64; 2] {
        [x[1], (self.force - self.c * x[1] - self.k * x[0]) / self.m]
    }

    fn euler(&self, x: [f64; 2], h: f64) -> [f64; 2] {
        let d = self.rhs(x);
        [x[0] + h * d[0], x[1] + h * d[1]]
    }

    fn rk4(&self, x: [f64; 2], h: f64) -> [f64; 2] {
        let add = |a: [f64; 2], b: [f64; 2], s: f64| [a[0] + s * b[0], a[1] + s * b[1]];
        let k1 = self.rhs(x);
        let k2 = self.rhs(add(x, k1, h / 2.0));
        let k3 = self.rhs(add(x, k2, h / 2.0));
        let k4 = self.rhs(add(x, k3, h));
        let mut out = x;
        for i in 0..2 {
            out[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out
    }
}

impl Model for Oscillator {
    fn table() -> &'static Table<Self> {
        &TABLE
    }

    fn exit_initialization(&mut self, _ctx: &Context) -> ModelResult {
        if self.m <= 0.0 {
            return Err(ModelError::error(format!(
                "parameter m = {} must be positive",
                self.m
            )));
        }
        if self.k < 0.0 || self.c < 0.0 {
            return Err(ModelError::error(format!(
                "parameters k = {} and c = {} must be >= 0",
                self.k, self.c
            )));
        }
        if self.substeps < 1 {
            return Err(ModelError::error(format!(
                "parameter substeps = {} must be >= 1",
                self.substeps
            )));
        }
        Ok(())
    }

    fn do_step(&mut self, _ctx: &Context, _t: f64, h: f64) -> ModelResult {
        assert!(
            self.substeps >= 1,
            "substeps = {} must be >= 1",
            self.substeps
        );
        let n = self.substeps;
        let dt = h / f64::from(n);
        let mut x = self.x;
        for _ in 0..n {
            x = if self.method == 1 {
                self.euler(x, dt)
            } else {
                self.rk4(x, dt)
            };
        }
        if self.discard && x[0].abs() > self.x_max {
            return Err(ModelError::discard(format!(
                "|x| = {} exceeds x_max = {}",
                x[0].abs(),
                self.x_max
            )));
        }
        self.x = x;
        Ok(())
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> ModelResult {
        x.copy_from_slice(&self.x);
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> ModelResult {
        self.x.copy_from_slice(x);
        Ok(())
    }

    fn get_derivatives(&mut self, _ctx: &Context, dx: &mut [f64]) -> ModelResult {
        dx.copy_from_slice(&self.rhs(self.x));
        Ok(())
    }
}
