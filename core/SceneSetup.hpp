#pragma once
// From a validated scene to what the engine is built from: the initial particles and box
// (random packing or LAMMPS data file) and the engine settings with the chosen effects.
#include <cstdint>

#include "core/Box.hpp"
#include "core/Engine.hpp"
#include "core/ParticleStore.hpp"
#include "core/config/SceneConfig.hpp"
#include "core/io/LammpsData.hpp"

namespace grains {

struct InitialState {
    ParticleStore particles;
    Box box;
};

// `sampleSeed` seeds the random placement; a LAMMPS data file ignores it.
InitialState makeInitialState(const SceneConfig& scene, std::uint64_t sampleSeed);

// Particles from LAMMPS data (atom_style sphere): positions shifted so the box starts at
// the origin, masses from the areal density (the file's density column is LAMMPS's 3D one).
InitialState importLammpsData(const LammpsData& data, double density, double inertiaFactor);

EngineSettings engineSettingsFor(const SceneConfig& scene);

// The largest stable velocity-Verlet step for the stiffest contact of the scene: the
// lightest pair oscillates at omega^2 = 2 k / m_min, with k the larger of k_n and the
// rotating tangential spring k_t (1 + 1/inertia_factor); dt < 2/omega without damping,
// less with pair or global drag (see SceneSetup.cpp).
double stableTimeStep(const SceneConfig& scene);

// Throws InputError naming the bound when the scene's dt is not below it.
void checkTimeStep(const SceneConfig& scene);

}  // namespace grains
