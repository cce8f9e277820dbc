"""A drop-in for Robotarium's single-integrator barrier certificate, built on relsafe's decentralized filters.

Robotarium's ``create_single_integrator_barrier_certificate(barrier_gain=100, safety_radius=0.17,
magnitude_limit=0.2)`` returns ``f(dxi, x)`` for (2, N) arrays; so does :func:`create_si_barrier_certificate`,
with the same keywords and defaults, so a script swaps one line::

    from relsafe.robotarium import create_si_barrier_certificate
    si_barrier_cert = create_si_barrier_certificate()      # was: create_single_integrator_barrier_certificate()
    dxi = si_barrier_cert(dxi, x[:2, :])

Each robot i solves its own QP (relsafe's ``filter_velocity_neighbours``): the half-plane of the chosen family
at its own estimate p̂_ij of every other robot, with its share w of each pair's barrier. How the keywords map to
relsafe's constants, and what differs from Robotarium's centralized certificate: docs/python.md, "Robotarium".
"""
import math

from ._relsafe import ConditionParams, SafetyFilter, SingleIntegratorCertificate, UnicycleCertificate

__all__ = ["create_si_barrier_certificate", "create_uni_barrier_certificate", "robotarium_alpha"]


def robotarium_alpha(barrier_gain, safety_radius):
    """The linear gain α whose decentralized pair constraint matches Robotarium's cubic one where it bites.

    Robotarium asks ḣ ≥ −γ h³ with h = ‖x_i − x_j‖² − r²; the pair of relsafe's half-planes (shares summing to
    1) asks ḣ ≥ −2α h (Corollary 1, (4.5)). The two agree at h = 3r² (centre distance 2r) when
    α = γ (3r²)² / 2.
    """
    return 0.5 * barrier_gain * (3.0 * safety_radius**2) ** 2


def create_si_barrier_certificate(barrier_gain=100, safety_radius=0.17, magnitude_limit=0.2, *, family="cor1",
                                  alpha=None, share=0.5, gamma=0.0, eta=0.5, activation_range=math.inf,
                                  moment_inflation=1.0, estimates=None, covariances=None):
    """Returns f(dxi, x) -> dxi for (2, N) arrays of single-integrator velocities and positions.

    barrier_gain, safety_radius, magnitude_limit: Robotarium's keywords. safety_radius is the centre-to-centre
    distance, so R = safety_radius / 2 (relsafe's collision is ‖p‖ < 2R); barrier_gain gives
    α = robotarium_alpha(barrier_gain, safety_radius) unless ``alpha`` is given; magnitude_limit gives the box
    U_ad = [−m/√2, m/√2]² (inside the disc ‖v‖ ≤ m, so k_b = m satisfies Assumption 1).
    family: cor1 (the estimate is trusted), prop1 / prop2 (‖e‖ ≤ gamma), thm6 (PrCBF with risk eta and the
    moments of each estimate's covariance). share: this robot's w of every pair (½: both robots do half).
    estimates: (N, N, 2), estimates[i, j] = robot i's estimate of x_j − x_i (NaN: use the true positions);
    covariances: (N, N, 2, 2) of those estimates. Both may also be passed at each call:
    f(dxi, x, estimates=..., covariances=...).
    """
    if not safety_radius > 0 or not magnitude_limit > 0 or not barrier_gain > 0:
        raise ValueError("barrier_gain, safety_radius and magnitude_limit must be > 0")
    if alpha is None:
        alpha = robotarium_alpha(barrier_gain, safety_radius)
    half = magnitude_limit / math.sqrt(2.0)
    params = ConditionParams(R=0.5 * safety_radius, alpha=alpha, w=share, gamma=gamma, kb=magnitude_limit, eta=eta,
                             M=0.0, Mdot=0.0, gamma_h=0.0, m1=0.0, m2=0.0)
    flt = SafetyFilter(family, params, v_box=[[-half, half], [-half, half]], activation_range=activation_range,
                       moment_inflation=moment_inflation)
    certificate = SingleIntegratorCertificate(flt, share)
    if estimates is None and covariances is None:
        return certificate

    def f(dxi, x, estimates=estimates, covariances=covariances):
        return certificate(dxi, x, estimates, covariances)

    f.certificate = certificate
    return f


def create_uni_barrier_certificate(barrier_gain=100, safety_radius=0.12, projection_distance=0.05, magnitude_limit=0.2,
                                   **options):
    """Returns f(dxu, x) -> dxu for (2, N) unicycle inputs [v; omega] and (3, N) poses, as Robotarium's
    create_unicycle_barrier_certificate does: each robot's point at projection_distance l ahead of its wheel axis
    is a single integrator (relsafe's unicycle.hpp), filtered by create_si_barrier_certificate with the safety
    radius safety_radius + l (so that the robots stay safety_radius apart) and mapped back. ``options``: the
    keywords of create_si_barrier_certificate except estimates and covariances (the true poses are used).
    """
    if "estimates" in options or "covariances" in options:
        raise ValueError("the unicycle certificate uses the true poses: no estimates or covariances")
    si = create_si_barrier_certificate(barrier_gain=barrier_gain, safety_radius=safety_radius + projection_distance,
                                       magnitude_limit=magnitude_limit, **options)
    return UnicycleCertificate(si, projection_distance)
