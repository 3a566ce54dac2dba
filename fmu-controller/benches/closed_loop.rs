//! The paper's 10 s closed loop (IFSM, 1 ms communication step) driven natively from Rust
//! through the C ABI of the two built shared objects, wired by equal names
//! (`make bench`; figures in docs/PERFORMANCE.md).

use criterion::{Criterion, criterion_group, criterion_main};
use fmi2_export::importer::{ClosedLoop, Library};

fn library(name: &str) -> Library {
    let exe = std::env::current_exe().expect("bench executable path");
    let path = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join(format!("lib{name}.so"));
    Library::load(&path).unwrap_or_else(|e| {
        panic!(
            "{e}: build it first with `cargo build --release --lib -p fmu-plant -p fmu-controller`"
        )
    })
}

fn bench(c: &mut Criterion) {
    let (pi, ci) = (
        fmu_plant::variables::info(),
        fmu_controller::variables::info(),
    );
    let (pl, cl) = (library("fmu_plant"), library("fmu_controller"));
    let (pg, cg) = (model_description::guid(pi), model_description::guid(ci));
    let mut group = c.benchmark_group("closed loop");
    group.sample_size(10);
    group.bench_function(
        "IFSM 10 s at 1 ms, native Rust master through the C ABI",
        |b| {
            b.iter(|| {
                let mut plant = pl.instantiate("plant", &pg).unwrap();
                let mut ctl = cl.instantiate("controller", &cg).unwrap();
                plant.initialize(None, &[]).unwrap();
                ctl.initialize(None, &[]).unwrap();
                let mut lp = ClosedLoop::new((plant, pi), (ctl, ci));
                let h = 1e-3;
                for i in 0..10_000 {
                    lp.step(i as f64 * h, h).unwrap();
                }
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
