//! The paper's 10 s closed loop (IFSM, 1 ms communication step) run by the co-simulation
//! engine (`cosim`) through the C ABI of the two built shared objects, wired by equal names
//! (`make bench`; figures in docs/PERFORMANCE.md).

#[path = "../tests/native_master/mod.rs"]
mod native_master;

use criterion::{Criterion, criterion_group, criterion_main};
use native_master::{STEP, closed_loop};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("closed loop");
    group.sample_size(10);
    group.bench_function(
        "IFSM 10 s at 1 ms, the cosim engine through the C ABI",
        |b| {
            b.iter(|| {
                let mut l = closed_loop(None);
                (0..10_000).for_each(|_| l.step(STEP).unwrap());
            })
        },
    );
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
