//! `fmi2DoStep` of the built shared object, called through the C ABI as an importer
//! would (`cargo bench -p fmu-plant`; figures in docs/PERFORMANCE.md).

use criterion::{Criterion, criterion_group, criterion_main};
use fmi_import::Library;
use fmu_plant::variables::info;
use std::path::PathBuf;

/// `target/release/libfmu_plant.so`, next to the bench executable's `deps/`.
fn library() -> PathBuf {
    let exe = std::env::current_exe().expect("bench executable path");
    exe.parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join("libfmu_plant.so")
}

fn bench(c: &mut Criterion) {
    let lib = Library::load(&library()).expect("built shared object");
    let guid = model_description::guid(info());
    for h in [1e-3, 1e-2] {
        let mut slave = lib.instantiate("bench", &guid).expect("instance");
        // Free vibration of the paper's configuration with link 1 bent by 1 cm.
        slave
            .initialize(None, &[(info().vr("delta11").expect("delta11"), 0.01)])
            .expect("initialised");
        let mut t = 0.0;
        c.bench_function(
            &format!("fmi2DoStep {} ms (DormandPrince45, rtol 1e-8)", h * 1e3),
            |b| {
                b.iter(|| {
                    slave.do_step(t, h).expect("step");
                    t += h;
                })
            },
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
