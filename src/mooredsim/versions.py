"""Model-code versions, one per physics component.

Snakemake does not track ``src/``. Each rule that depends on model code takes the
version of the components it uses as a ``params:`` entry, so bumping one of these
strings reruns exactly the jobs whose results it changes.  Bump a version when a
change alters numbers (physics, numerics, defaults); do not bump it for refactors.
"""

HYDRO = "4"  # hull mesh, Capytaine sweep (deterministic Prony decomposition at omega = inf, one BLAS thread), retardation functions (damping tail, Ogilvie A_inf), state-space radiation by passive frequency-domain vector fitting
FORCING = "1"  # spectra, FFT synthesis, drift, wind, long waves
SOLVER = "6"  # Cummins integrator (verlet default since 3), lines, fenders, effects (inline fender tanh since 4; static equilibrium by compiled Newton since 5, retried 1 cm off a fender-face kink since 6)
ANALYSIS = "1"  # crossings, PDFs, spectra, skill metrics
CAMPAIGN = "1"  # measurement format, sensor model, synthetic campaign
DIAGNOSIS = "6"  # tie-break also where step 4 separates but the runner-up's linear share is >= confirm_share of the top's; residual maps, candidate signatures (SNR-stepped doses, both sides of off for signed candidates), ranking with separation from the runner-up, tie-break by a strength-only screen of the non-separated candidates on 3 seeds (shape search for the winner only), multi-parameter calibration
OPERABILITY = "1"  # spectral types, limits, statistics


def solver_chain() -> str:
    """Version string of everything a time-domain run depends on."""
    return f"hydro{HYDRO}-forcing{FORCING}-solver{SOLVER}"
