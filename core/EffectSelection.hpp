#pragma once
// Decides once, from the scene's parameters and its explicit [effects] choices, which
// effects the kernels compute: mu = 0 with gamma_t = 0 means no tangential work, no
// history, no torque and no rotation update; a zero rate means no drag term.
#include "core/config/SceneConfig.hpp"
#include "kernels/EffectSet.hpp"

namespace grains {

EffectSet selectEffects(const ContactConfig& contact, const DragConfig& drag,
                        const EffectsConfig& explicitChoice);

// The same set with friction (and what only friction needs) switched off: `compress`.
EffectSet withoutFriction(EffectSet e);

}  // namespace grains
