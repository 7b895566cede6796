//! Evaluation allocates nothing, the guard's box and hull tests included: counted with a global
//! allocator that tallies every allocation.

// The only unsafe code in the project: a test allocator that forwards to the system's.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use softleg_nets::{Activation, Hull, Layer, Net, OutOfBoxCount, OutsidePolicy, Signal};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted: only the measuring thread's, so that the
    /// test harness's own threads, allocating now and then beside it, do not count.
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // A const-initialised Cell has no destructor: reading it never allocates.
        if COUNTED.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn forward_evaluation_does_not_allocate() {
    let hidden = |i: usize, o: usize| Layer {
        inputs: i,
        outputs: o,
        weights: (0..i * o).map(|k| (k as f64 * 0.37).sin()).collect(),
        biases: (0..o).map(|k| (k as f64 * 0.11).cos()).collect(),
        activation: Activation::Tansig,
    };
    let mut last = hidden(20, 2);
    last.activation = Activation::Linear;
    let net = Net::new(
        vec![
            Signal::new("m", "g", 0.0, 4.0),
            Signal::new("p", "kPa", 0.0, 72.0),
        ],
        vec![
            Signal::new("theta", "deg", 30.0, 180.0),
            Signal::new("tau", "N m", 0.0, 80.0),
        ],
        vec![hidden(2, 20), hidden(20, 20), last],
    )
    .unwrap()
    .with_hull(Hull::from_points(&[[0.0, 0.0], [4.0, 10.0], [4.0, 72.0], [1.0, 30.0]]).unwrap())
    .unwrap();
    let mut y = [0.0; 2];
    let mut count = OutOfBoxCount::default();
    COUNTED.set(true);
    let before = ALLOCATIONS.load(Ordering::SeqCst);
    let mut sum = 0.0;
    for k in 0..1000 {
        let x = [k as f64 * 0.005, k as f64 * 0.09];
        net.eval_into(&x, &mut y).unwrap();
        sum += y[0];
        net.eval_guarded(&[5.0, 80.0], &mut y, OutsidePolicy::Clamp, &mut count)
            .unwrap();
        sum += y[1];
        // Inside the box, in and out of the hull.
        net.eval_guarded(&x, &mut y, OutsidePolicy::Flag, &mut count)
            .unwrap();
        sum += y[0];
    }
    let after = ALLOCATIONS.load(Ordering::SeqCst);
    COUNTED.set(false);
    assert!(sum.is_finite());
    assert!(
        count.outside_hull > 1000 && count.outside_hull < 2000,
        "the hull was tested: {count:?}"
    );
    assert_eq!(
        after,
        before,
        "evaluation allocated {} times",
        after - before
    );
}
