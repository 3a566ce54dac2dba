//! No heap allocation per `fmi2DoStep` of either FMU, after initialisation (issue:
//! performance).
//!
//! A counting `#[global_allocator]` sees only the allocations of the binary it is linked
//! into; a shared object loaded with dlopen has an allocator of its own. So this test links
//! both FMU crates as Rust libraries and calls the generic functions of `fmi2_export::abi`
//! that their exported `fmi2*` symbols forward to one for one (`export_fmu!`): the very
//! code of the shared objects, C arguments and all, with the allocator counting. It counts
//! per thread, so the test harness's own threads do not interfere.

use cosim::Description;
use cosim::wiring::Wiring;
use fmi2_export::Model;

use fmi2_export::abi;
use fmi2_export::fmi_sys::fmi2::{
    self as f, fmi2CallbackFunctions, fmi2Component, fmi2Status_fmi2OK as OK,
};
use fmu_controller::IfsmController;
use fmu_plant::Plant;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::ffi::CString;
use std::ptr;

/// The system allocator, counting the allocations of the current thread.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|n| n.set(n.get() + 1));
}

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, layout, size) }
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// An instance of `M`, instantiated, set up and initialised through the C ABI.
struct Instance<M: Model> {
    c: fmi2Component,
    _model: std::marker::PhantomData<M>,
}

impl<M: Model> Instance<M> {
    fn new(start: &[(u32, f64)]) -> Self {
        let name = CString::new("allocations").unwrap();
        let guid = CString::new(model_description::guid(M::info())).unwrap();
        let callbacks = fmi2CallbackFunctions {
            logger: Some(f::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        };
        // SAFETY: valid strings and callbacks; the instance is used as FMI 2.0 prescribes
        // and freed on drop.
        unsafe {
            let c = abi::instantiate::<M>(
                name.as_ptr(),
                f::fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &callbacks,
                0,
                0,
            );
            assert!(!c.is_null());
            let me = Self {
                c,
                _model: std::marker::PhantomData,
            };
            assert_eq!(abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), OK);
            for &(vr, v) in start {
                me.set(&[vr], &[v]);
            }
            assert_eq!(abi::enter_initialization_mode::<M>(c), OK);
            assert_eq!(abi::exit_initialization_mode::<M>(c), OK);
            me
        }
    }

    fn set(&self, vr: &[u32], values: &[f64]) {
        // SAFETY: both arrays have vr.len() elements.
        let status = unsafe { abi::set_real::<M>(self.c, vr.as_ptr(), vr.len(), values.as_ptr()) };
        assert_eq!(status, OK);
    }

    fn get(&self, vr: &[u32], values: &mut [f64]) {
        // SAFETY: both arrays have vr.len() elements.
        let status =
            unsafe { abi::get_real::<M>(self.c, vr.as_ptr(), vr.len(), values.as_mut_ptr()) };
        assert_eq!(status, OK);
    }

    fn step(&self, t: f64, h: f64) {
        // SAFETY: a live, initialised Co-Simulation instance.
        assert_eq!(unsafe { abi::do_step::<M>(self.c, t, h, 1) }, OK);
    }
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        // SAFETY: freed once.
        unsafe { abi::free_instance::<M>(self.c) }
    }
}

#[test]
fn do_step_allocates_nothing_in_the_closed_loop_and_in_free_vibration() {
    const H: f64 = 1e-3;
    // The paper's IFSM loop: 100 steps to settle, then 2000 counted.
    let plant = Instance::<Plant>::new(&[]);
    let ctl = Instance::<IfsmController>::new(&[]);
    let (pi, ci) = (Plant::info(), IfsmController::info());
    // Wired by the engine's rule (equal names), from the tables' model descriptions.
    let describe = |info| Description::of_table(info).unwrap();
    let (dp, dc) = (describe(pi), describe(ci));
    let descriptions = [&dp, &dc];
    let wiring = Wiring::by_name(&["plant", "controller"], &descriptions);
    let (p2c, c2p) = (
        wiring.real_value_references(&descriptions, 0, 1),
        wiring.real_value_references(&descriptions, 1, 0),
    );
    let (mut y, mut u) = (vec![0.0; p2c.0.len()], vec![0.0; c2p.0.len()]);
    let (mut in_steps, mut in_exchange) = (0, 0);
    for i in 0..2100 {
        let t = i as f64 * H;
        let exchange = allocations(|| {
            plant.get(&p2c.0, &mut y);
            ctl.set(&p2c.1, &y);
            ctl.get(&c2p.0, &mut u);
            plant.set(&c2p.1, &u);
        });
        let steps = allocations(|| {
            plant.step(t, H);
            ctl.step(t, H);
        });
        if i >= 100 {
            (in_steps, in_exchange) = (in_steps + steps, in_exchange + exchange);
        }
    }
    // The plant alone in free vibration (the last stage reused at every step).
    let free = Instance::<Plant>::new(&[(
        fmu_plant::variables::info().vr("delta11").expect("delta11"),
        0.01,
    )]);
    (0..100).for_each(|i| free.step(i as f64 * H, H));
    let in_free = allocations(|| (100..2100).for_each(|i| free.step(i as f64 * H, H)));
    println!(
        "allocations in 2000 steps: closed-loop fmi2DoStep {in_steps}, exchange (fmi2GetReal, \
         fmi2SetReal) {in_exchange}; free vibration fmi2DoStep {in_free}"
    );
    assert_eq!((in_steps, in_free), (0, 0));
    assert_eq!(in_exchange, 0);
    // The counter does count: instantiation allocates.
    assert!(allocations(|| drop(Instance::<Plant>::new(&[]))) > 0);
}
