"""Model-code versions, one per physics component.

Snakemake does not track ``src/``. Each rule that depends on model code takes the
version of the components it uses as a ``params:`` entry, so bumping one of these
strings reruns exactly the jobs whose results it changes.  Bump a version when a
change alters numbers (physics, numerics, defaults); do not bump it for refactors.
"""

HYDRO = "3"  # hull mesh, Capytaine sweep, retardation functions (damping tail, Ogilvie A_inf), state-space fits (LS residues, passivity)
FORCING = "1"  # spectra, FFT synthesis, drift, wind, long waves
SOLVER = "6"  # Cummins integrator (verlet default since 3), lines, fenders, effects (inline fender tanh since 4; static equilibrium by compiled Newton since 5, retried 1 cm off a fender-face kink since 6)
ANALYSIS = "1"  # crossings, PDFs, spectra, skill metrics
CAMPAIGN = "1"  # measurement format, sensor model, synthetic campaign
DIAGNOSIS = "7"  # the diagnosed model carries the instrument's noise (manifest, campaign.sensor datasheet, or estimated from the records' high-frequency floor), cells within that noise are not evidence in the words; tie-break also where step 4 separates but the runner-up's linear share is >= confirm_share of the top's; residual maps, candidate signatures (SNR-stepped doses, both sides of off for signed candidates), ranking with separation from the runner-up, tie-break by a strength-only screen of the non-separated candidates on 3 seeds (shape search for the winner only), multi-parameter calibration
OPERABILITY = "1"  # spectral types, limits, statistics


def solver_chain() -> str:
    """Version string of everything a time-domain run depends on."""
    return f"hydro{HYDRO}-forcing{FORCING}-solver{SOLVER}"
