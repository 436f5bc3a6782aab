//! What a frictionless viscous network cannot carry, and how the solver regularises it
//! (`docs/network.md`, *Regularisation*).
//!
//! - **Rattlers and floppy modes.** A particle with no contact, or with contacts that span
//!   fewer than three directions, leaves the operator singular (a frictionless contact resists
//!   only the change of its length; a packing's rigid translation is free too). Every particle
//!   (and every servo wall and the box) gets a drag `c_d/dt = drag_ratio * mean_c k_c`, a
//!   fraction of the mean contact tangent of the step (`k_c ~ eta/dt` for a sintering
//!   contact), on its velocity relative to the box's affine flow. A rattler with no force on it
//!   stays where it is; a loaded particle moves by `drag_ratio` relatively less than without
//!   it. The default is [`DEFAULT_DRAG_RATIO`].
//! - **Zero necks.** A sintering contact's viscosity `eta ~ a^4` vanishes with its neck, while
//!   its driving force does not: the force jumps from 0 to `-F_s(0)` when the spheres touch.
//!   A contact is admitted to a step only when its overlap at the step's start is above
//!   `smallest_overlap * R*` ([`DEFAULT_SMALLEST_NECK`]); one that closes during a step (or
//!   is below that overlap) joins at the first step that starts with it above. A pair apart
//!   by less than `1e-3` of what the error control resolves is brought into touch at a step's
//!   start (both spheres moved by half the gap): a neck that grows from its touch as
//!   `(t - t_touch)^(1/3)` is otherwise never closed by steps that shrink with the gap.
//! - **Contacts that open** during a step carry the law's zero force at the end of the step
//!   (their tangent is 0 there) and their state is reset after it; Newton's updates are
//!   limited so that no overlap changes by more than a tenth of the smallest radius per
//!   iteration.

/// Default drag ratio `c_d/(dt mean k_c)`: far below the contacts' coefficients, so the
/// drag changes results by about this fraction (tested below `1e-4`).
pub const DEFAULT_DRAG_RATIO: f64 = 1e-9;

/// Default smallest overlap at which a contact is admitted to a step, over its `R*`: `1e-12`
/// (a neck of `2e-6 R*` with the Coble law; it grows past that in a few ns at the sintering
/// temperatures of `docs/model.md`).
pub const DEFAULT_SMALLEST_NECK: f64 = 1e-12;

/// The drag `c_d/dt` in N/m for a step whose contacts have the tangents `k`.
pub(crate) fn drag(ratio: f64, mean_tangent: f64) -> f64 {
    if mean_tangent > 0.0 && mean_tangent.is_finite() {
        ratio * mean_tangent
    } else {
        // No contact carries anything: the drag only has to keep the operator invertible.
        ratio
    }
}
