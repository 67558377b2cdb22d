//! Flush-to-zero / denormals-are-zero for the duration of a step.
//!
//! Decaying velocities (rapier's joint solver, damped soft nodes) pass through subnormal
//! floats, which cost ~100 cycles per operation on x86 and made whole runs several times
//! slower. Every step runs with FTZ/DAZ set and the caller's floating-point control word
//! restored afterwards, so the CLI, Python and rayon worker threads all get the same fast,
//! bit-identical arithmetic whatever their own settings.
#![allow(unsafe_code)]

/// MXCSR with every exception masked, round-to-nearest, FTZ (bit 15) and DAZ (bit 6): a fixed
/// control word rather than the caller's OR'd with FTZ/DAZ, so a caller's rounding mode cannot
/// change results either.
#[cfg(target_arch = "x86_64")]
const STEP_MXCSR: u32 = 0x1F80 | 0x8000 | 0x0040;

/// While alive, the current thread computes with [`STEP_MXCSR`]; dropping it restores the
/// caller's control word.
pub(crate) struct StepFloatMode {
    #[cfg(target_arch = "x86_64")]
    saved: u32,
}

impl StepFloatMode {
    /// Saves the caller's floating-point mode and switches to the step's.
    #[inline]
    pub(crate) fn enter() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            // SAFETY: MXCSR only controls rounding, exception masks and denormal handling of this
            // thread; all exceptions stay masked, so no instruction can trap.
            #[allow(deprecated)]
            let saved = unsafe {
                let saved = std::arch::x86_64::_mm_getcsr();
                std::arch::x86_64::_mm_setcsr(STEP_MXCSR);
                saved
            };
            Self { saved }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Self {}
        }
    }
}

impl Drop for StepFloatMode {
    #[inline]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: restores the control word saved in `enter`.
        #[allow(deprecated)]
        unsafe {
            std::arch::x86_64::_mm_setcsr(self.saved);
        }
    }
}

/// Sets FTZ/DAZ (and round-to-nearest, all exceptions masked) on the calling thread for good.
///
/// [`step`](super::step) does this by itself for its own duration; call this only to make code
/// outside the step (a benchmark loop, post-processing) compute the same way.
pub fn flush_denormals() {
    std::mem::forget(StepFloatMode::enter());
}

/// Whether FTZ and DAZ are set on the calling thread (always `false` off x86-64).
pub fn denormals_flushed() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: reading MXCSR has no side effect.
        #[allow(deprecated)]
        let csr = unsafe { std::arch::x86_64::_mm_getcsr() };
        csr & 0x8040 == 0x8040
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Inside the guard the smallest normal f64 halved flushes to zero; after it the caller's
    /// (default, gradual-underflow) mode is back and the same division gives a subnormal.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn guard_flushes_and_restores() {
        let tiny = std::hint::black_box(f64::MIN_POSITIVE);
        let before = denormals_flushed();
        {
            let _mode = StepFloatMode::enter();
            assert!(denormals_flushed());
            assert_eq!(std::hint::black_box(tiny) / 2.0, 0.0);
        }
        assert_eq!(denormals_flushed(), before);
        if !before {
            assert!(std::hint::black_box(tiny) / 2.0 > 0.0);
        }
    }

    /// Runs `steps` steps of the small sponge press on a fresh thread whose caller-side MXCSR is
    /// `caller_csr` while stepping, returning the state hash. The model and the initial state
    /// are built in the default mode first: building them is not part of the step.
    #[cfg(target_arch = "x86_64")]
    fn sponge_hash_with_caller_mode(caller_csr: u32, steps: usize) -> u64 {
        std::thread::spawn(move || {
            let scene = crate::scenes::sponge_lattice([5, 5, 3]).unwrap();
            let mut state = scene.initial_state();
            // SAFETY: all exceptions stay masked (0x1F80 bits are set by every caller below).
            #[allow(deprecated)]
            unsafe {
                std::arch::x86_64::_mm_setcsr(caller_csr)
            };
            crate::step::step_n(&scene.model, &mut state, steps).unwrap();
            for _ in 0..steps {
                crate::step::step(&scene.model, &mut state).unwrap();
            }
            // SAFETY: as above.
            #[allow(deprecated)]
            let after = unsafe { std::arch::x86_64::_mm_getcsr() };
            assert_eq!(after & !0x3F, caller_csr & !0x3F, "step must restore the caller's mode");
            state.hash()
        })
        .join()
        .unwrap()
    }

    /// The step's arithmetic does not depend on the caller's mode: default gradual underflow,
    /// FTZ/DAZ already set, and round-toward-zero all give bit-identical states.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn results_independent_of_caller_float_mode() {
        let steps = 300;
        let default_mode = sponge_hash_with_caller_mode(0x1F80, steps);
        let flushed = sponge_hash_with_caller_mode(0x1F80 | 0x8040, steps);
        let toward_zero = sponge_hash_with_caller_mode(0x1F80 | 0x6000, steps);
        assert_eq!(default_mode, flushed);
        assert_eq!(default_mode, toward_zero);
    }
}
