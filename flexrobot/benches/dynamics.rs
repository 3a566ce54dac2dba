//! One dynamics evaluation (D, h, Cholesky solve), by the generated code and by the
//! generalised-particle sums it replaced, and the Jacobian ∂ẏ/∂(y, u) by the exact tangent
//! and by central differences: `cargo bench -p flexrobot`.

use criterion::{Criterion, criterion_group, criterion_main};
use flexrobot::state::{N_DOF, N_STATES, initial_state};
use flexrobot::{Inputs, Params, Robot};
use numerics::integrate::{Integrator, Method, Tolerances};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let robot = Robot::new(Params::default()).unwrap();
    let mut y = initial_state();
    y[4] = 0.01;
    y[N_DOF + 2] = 0.3;
    let u = Inputs {
        tau0: 1.0,
        tau_m: [0.5, 0.2],
        d: [0.0; 3],
    };
    c.bench_function("derivative (D, h, Cholesky solve)", |b| {
        b.iter(|| robot.derivative(black_box(&y), black_box(&u)))
    });
    c.bench_function("derivative_by_particles (reference D, h)", |b| {
        b.iter(|| robot.derivative_by_particles(black_box(&y), black_box(&u)))
    });
    let (x, x_dot) = flexrobot::state::split(&y);
    c.bench_function("mass_and_bias", |b| {
        b.iter(|| robot.mass_and_bias(black_box(&x), black_box(&x_dot)))
    });
    c.bench_function("mass_and_bias_by_particles (reference)", |b| {
        b.iter(|| robot.mass_and_bias_by_particles(black_box(&x), black_box(&x_dot)))
    });
    let t = robot.tangent(&y, &u).unwrap();
    let mut dy = flexrobot::State::zeros();
    dy[2] = 1.0;
    c.bench_function("tangent: the point (D, ẏ), once per Jacobian", |b| {
        b.iter(|| robot.tangent(black_box(&y), black_box(&u)).unwrap())
    });
    c.bench_function("tangent: one column (dD, dh, solve)", |b| {
        b.iter(|| t.apply(black_box(&dy), black_box(&Inputs::default())))
    });
    c.bench_function("central difference: one column (two derivatives)", |b| {
        b.iter(|| {
            let h = 1e-6;
            let (mut p, mut m) = (y, y);
            p[2] += h;
            m[2] -= h;
            let dp = robot.derivative(black_box(&p), &u).unwrap();
            let dm = robot.derivative(black_box(&m), &u).unwrap();
            (dp - dm) / (2.0 * h)
        })
    });
    c.bench_function("DormandPrince45 advance 10 ms (rtol 1e-8)", |b| {
        let mut integ: Integrator<N_STATES> =
            Integrator::new(Method::DormandPrince45, Tolerances::default()).unwrap();
        integ
            .advance(|_, y| robot.derivative(y, &u), 0.0, &y, 0.01)
            .unwrap();
        b.iter(|| {
            let mut i = integ.clone();
            i.advance(|_, y| robot.derivative(y, &u), 0.0, black_box(&y), 0.01)
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
