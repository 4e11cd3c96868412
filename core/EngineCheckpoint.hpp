#pragma once
// The complete state of an Engine in an HDF5 group, so that a restored engine continues
// bitwise as the saved one would have: every particle array (forces and list-build
// positions included), the Verlet list with its history exactly as built (a rebuild at
// another moment would change the pair order and the next rebuild time), both boxes, the
// axis controls, the clocks, the pair sums the barostat reads, the effect set and the
// contact parameters. Scratch buffers that every step overwrites are not stored.
#include <string>

#include "core/Engine.hpp"
#include "core/io/Hdf5File.hpp"

namespace grains {

void saveEngine(const Engine& engine, Hdf5File& file, const std::string& group);

// `settings` are the scene's (the thread count may differ from the saved run's: results do
// not depend on it). InputError when the group is not a saved engine or was saved with
// other settings (time step, skin, sort interval, drag, kernel, barostat stress).
Engine restoreEngine(const Hdf5File& file, const std::string& group,
                     const EngineSettings& settings);

// Number of particles of a saved engine (to choose the settings before restoring).
std::size_t savedParticleCount(const Hdf5File& file, const std::string& group);

}  // namespace grains
