#include "core/EffectSelection.hpp"

namespace grains {

EffectSet selectEffects(const ContactConfig& c, const DragConfig& d, const EffectsConfig& x) {
    std::uint32_t bits = 0;
    const bool friction = x.friction.value_or(c.mu > 0.0 && c.kt > 0.0);
    // LAMMPS caps the total tangential force, drag included, at mu |f_n|: with mu = 0
    // it removes tangential drag too, so the LAMMPS convention does the same.
    const bool lammpsCap = c.coulomb == CoulombBasis::Total;
    const bool tdrag = c.gammaT > 0.0 && !(lammpsCap && c.mu == 0.0);
    if (friction) bits |= kFriction;
    if (tdrag) bits |= kTangentialDrag;
    if (x.pairDrag.value_or(true) && c.gammaN > 0.0) bits |= kNormalDrag;
    if (!x.pairDrag.value_or(true)) bits &= ~kTangentialDrag;
    if (x.globalDrag.value_or(d.rate > 0.0)) bits |= kGlobalDrag;
    const bool tangential = (bits & (kFriction | kTangentialDrag)) != 0;
    if (tangential && x.rotation.value_or(true)) bits |= kRotation;
    if (friction && lammpsCap) bits |= kTotalCoulomb;
    if (friction && c.history == HistoryKind::Projected) bits |= kProjectedHistory;
    return EffectSet{bits};
}

EffectSet withoutFriction(EffectSet e) {
    std::uint32_t bits = e.bits & ~(kFriction | kTotalCoulomb | kProjectedHistory);
    if (!(bits & kTangentialDrag)) bits &= ~kRotation;
    return EffectSet{bits};
}

}  // namespace grains
