#pragma once
// The engine: particles, box, Verlet list with contact history, and the kernels chosen
// once for the scene's effects. Protocols drive it through step(), the axis controls and
// the observables; it owns no policy about output.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/AlignedVector.hpp"
#include "core/Box.hpp"
#include "core/BoxControl.hpp"
#include "core/CellGrid.hpp"
#include "core/ForcePassSchedule.hpp"
#include "core/Observables.hpp"
#include "core/ParticleStore.hpp"
#include "core/ShareBalancer.hpp"
#include "core/VerletList.hpp"
#include "kernels/EffectDispatch.hpp"
#include "kernels/Integrator.hpp"
#include "kernels/PairKernelTypes.hpp"

namespace grains {

struct EngineSettings {
    ContactParams contact;
    double dragRate = 0.5;
    double skin = 0.3;
    std::int64_t sortEvery = 1000;  // steps between re-sorts along cells (0: never)
    int threads = 1;
    bool simd = true;                                     // false: the scalar reference kernel
    KernelPrecision precision = KernelPrecision::Double;  // of the SIMD contact law
    bool kineticInBarostat = false;
    EffectSet effects;
};

class Engine {
  public:
    Engine(ParticleStore particles, Box box, const EngineSettings& settings);

    // Advances n steps: kick-drift, list check, forces, kick, box controls.
    void step(std::int64_t n = 1);

    // Switches the compiled effect set (compress runs frictionless, then friction is
    // switched on); history is kept when both sets have the same kind, cleared otherwise.
    void setEffects(EffectSet effects);
    EffectSet effects() const { return settings_.effects; }
    void setContact(const ContactParams& contact) { settings_.contact = contact; }
    const EngineSettings& settings() const { return settings_; }

    void setAxisControl(int axis, AxisControl control);
    const AxisControl& axisControl(int axis) const {
        return controls_[static_cast<std::size_t>(axis)];
    }

    // Stress and counts from the last force evaluation; kinetic parts from the current velocities.
    Observables observe() const;
    const ParticleStore& particles() const { return p_; }
    // After changing a radius, mass or type here, call refreshForces().
    ParticleStore& mutableParticles() { return p_; }
    const Box& box() const { return box_; }
    const VerletList& list() const { return list_; }
    double time() const { return time_; }
    std::int64_t stepCount() const { return step_; }
    std::int64_t listBuilds() const { return list_.builds(); }

    // Recomputes forces at the current state without advancing the history (LAMMPS's
    // set-up evaluation): called at construction and after external changes.
    void refreshForces();

    // The largest time step for which the stiffest contact stays stable (Verlet: 2/omega_max).
    double stableTimeStep() const;

    // Splits the force chunks over the threads by these fractions, one per thread, until
    // the threads' measured speeds call for another split (core/ShareBalancer.hpp). The
    // bits do not depend on the split: for tests and experiments.
    void setThreadShares(std::span<const double> weights);

    // Frees what the force pass derives from the list (the gather table, the pair-force
    // slots), the list's storage kept for its next build and the cell binnings, e.g.
    // before the final state is copied out (then the peak of a run); the next force
    // evaluation derives them again, so nothing of the state is lost.
    void releaseScratch();

  private:
    friend struct EngineCheckpointAccess;  // core/EngineCheckpoint.cpp saves and restores
    void rebuildList();
    // driftAhead (with kickAhead, in a box that no control moves): each thread also runs
    // the next step's drift of its share once the share's chunks are summed, when no block
    // reads their positions any more; shareLargest_ then holds the displacements.
    void computeForces(bool updateHistory, bool kick, bool kickAhead = false,
                       bool driftAhead = false);
    void applyBoxControls();
    bool boxFixed() const {
        return controls_[0].mode == AxisMode::Fixed && controls_[1].mode == AxisMode::Fixed;
    }
    void scalePositions(double fx, double fy);
    double kineticNormalStress(int axis) const;  // from the last force pass

    ParticleStore p_;
    Box box_;
    EngineSettings settings_;
    KernelSet kernels_{};
    VerletList list_;
    CellGrid sortGrid_;
    // The pair forces as records (kernels/ForceRecord.hpp), in the slots of schedule_
    // (kPairBlock pairs each, reused within a force evaluation), written in full before
    // they are read: no zero-fill. One more record, zeros, that the gather table's padding
    // points at.
    AlignedBuffer<double> pairForce_;
    void planForcePass();       // after every list build or restore
    void planForcePassAgain();  // for a new split of the same list
    // The first half kick and the drift (kernels/Integrator.hpp) over the threads' shares:
    // the largest squared displacement since the build.
    double drift(const KickDriftArgs& ka);
    double driftShare(const KickDriftArgs& ka, std::size_t share);  // the largest displacement
    KickDriftArgs kickDriftArgs();  // for the next drift, from the current state
    void sizePairScratch();
    // The particles' constants by type, for the force sum (kernels/TypeTable.hpp); none
    // when their types do not fix them or the build gains nothing by it (kTypeTableHelps).
    // Derived by refreshForces() and on restore.
    std::optional<TypeTable> typeTable_;
    std::vector<PairBlockSums> blockSums_;
    ForcePassSchedule schedule_;
    ShareBalancer balancer_;
    std::vector<std::size_t> split_;    // the threads' shares of the force chunks (ShareBalancer)
    std::vector<double> shareLargest_;  // per share: its largest displacement of the drift
    std::array<double, 2> pendingScale_{1.0, 1.0};  // remap owed by the next kick-drift
    bool velocitiesAhead_ = false;      // the last force pass also gave the next first half kick
    std::vector<double> chunkKinetic_;  // per force chunk: sum m vx^2, sum m vy^2
    PairBlockSums sums_;
    std::array<AxisControl, 2> controls_{};
    Box boxAtBuild_;
    double time_ = 0.0;
    std::int64_t step_ = 0;
    std::int64_t lastSortStep_ = 0;
    double rmax_ = 0.0;
};

}  // namespace grains
