#include "core/Engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "core/Error.hpp"
#include "core/ThreadTeam.hpp"
#include "kernels/ForceRecord.hpp"
#include "kernels/PairForceReference.hpp"

namespace grains {

namespace {
constexpr std::size_t kParticleBlock = 4096;  // fixed blocks: thread-count-independent sums
// Work shares of the box scaling, elementwise: the size only balances threads (4096-particle
// blocks split N = 6,400 as 64:36).
constexpr std::size_t kScaleBlock = 512;

std::size_t blocksOf(std::size_t n, std::size_t block) {
    return (n + block - 1) / block;
}

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int historyComponentsFor(EffectSet e) {
    if (!e.has(kFriction)) return 0;
    return e.has(kProjectedHistory) ? 2 : 1;
}
}  // namespace

Engine::Engine(ParticleStore particles, Box box, const EngineSettings& settings)
    : p_(std::move(particles)),
      box_(box),
      settings_(settings),
      balancer_(static_cast<std::size_t>(std::max(1, settings.threads))) {
    if (p_.size() < 2) throw InputError("a scene needs at least 2 particles");
    for (std::size_t i = 0; i < p_.size(); ++i) rmax_ = std::max(rmax_, p_.radius[i]);
    const double listRange = 2.0 * rmax_ + settings_.skin;
    if (box_.lx <= 2.0 * listRange || box_.ly <= 2.0 * listRange)
        throw InputError("box " + std::to_string(box_.lx) + " x " + std::to_string(box_.ly) +
                         " is smaller than twice the list range " + std::to_string(listRange) +
                         " (2 R_max + skin): a disk would meet its own periodic image");
    settings_.threads = std::max(1, settings_.threads);
    kernels_ = kernelsFor(settings_.effects, settings_.simd, settings_.precision);
    list_.setHistoryComponents(historyComponentsFor(settings_.effects));
    rebuildList();
    refreshForces();
}

void Engine::setEffects(EffectSet effects) {
    const int before = list_.historyComponents(), after = historyComponentsFor(effects);
    settings_.effects = effects;
    kernels_ = kernelsFor(effects, settings_.simd, settings_.precision);
    if (before != after) list_.setHistoryComponents(after);
    refreshForces();
}

void Engine::setAxisControl(int axis, AxisControl control) {
    control.referenceLength = axis == 0 ? box_.lx : box_.ly;
    control.referenceTime = time_;
    controls_[static_cast<std::size_t>(axis)] = control;
}

void Engine::refreshForces() {
    typeTable_ = kTypeTableHelps ? typeTableOf(p_) : std::nullopt;
    computeForces(false, false);
    balancer_.discardPass();
}

double Engine::stableTimeStep() const {
    // The stiffest oscillator is a pair of the lightest particles: omega^2 = 2 k_n / m_min.
    double mmin = p_.mass[0];
    for (std::size_t i = 1; i < p_.size(); ++i) mmin = std::min(mmin, p_.mass[i]);
    return 2.0 / std::sqrt(2.0 * settings_.contact.kn / mmin);
}

void Engine::rebuildList() {
    const std::size_t n = p_.size();
    // The box shrinks under compression and strain; below this the minimum image is wrong.
    const double listRange = 2.0 * rmax_ + settings_.skin;
    if (box_.lx <= 2.0 * listRange || box_.ly <= 2.0 * listRange)
        throw RunError("box " + std::to_string(box_.lx) + " x " + std::to_string(box_.ly) +
                       " at step " + std::to_string(step_) +
                       " is smaller than twice the list range " + std::to_string(listRange) +
                       " (2 R_max + skin): a disk would meet its own periodic image; likely "
                       "cause: a strain too large for this few particles");
    parallelFor(settings_.threads, n, [&](std::size_t i) {  // elementwise: any split
        const double sx = std::floor(p_.x[i] / box_.lx), sy = std::floor(p_.y[i] / box_.ly);
        if (sx != 0.0) {
            p_.x[i] -= sx * box_.lx;
            p_.imageX[i] += static_cast<std::int32_t>(sx);
        }
        if (sy != 0.0) {
            p_.y[i] -= sy * box_.ly;
            p_.imageY[i] += static_cast<std::int32_t>(sy);
        }
        // Rounding can land exactly on the upper edge.
        if (p_.x[i] >= box_.lx) p_.x[i] = 0.0, ++p_.imageX[i];
        if (p_.y[i] >= box_.ly) p_.y[i] = 0.0, ++p_.imageY[i];
    });
    // The pair-force slots stay: a few blocks' worth (ForcePassSchedule), not worth a
    // release and a fresh allocation (page faults) at every rebuild.
    const bool sortDue = settings_.sortEvery > 0 &&
                         (list_.builds() == 0 || step_ - lastSortStep_ >= settings_.sortEvery);
    if (sortDue && sortGrid_.bin(p_.x.data(), p_.y.data(), n, box_, 2.0 * rmax_ + settings_.skin,
                                 settings_.threads)) {
        const auto& order = sortGrid_.members();
        p_.permute(order);
        list_.relabel(order);
        lastSortStep_ = step_;
        sortGrid_.release();
    }
    list_.build(p_, box_, settings_.skin, settings_.threads, balancer_.weights());
    parallelFor(settings_.threads, n,
                [&](std::size_t i) { p_.xBuild[i] = p_.x[i], p_.yBuild[i] = p_.y[i]; });
    boxAtBuild_ = box_;
    planForcePass();
}

void Engine::planForcePass() {
    split_ = balancer_.split(list_.forceChunkCount());
    schedule_.plan(list_.chunkBlocks, blocksOf(list_.pairCount(), kPairBlock), split_);
    list_.placePairForces(schedule_.blockSlots(), schedule_.slotCount(), settings_.threads);
    sizePairScratch();
}

void Engine::sizePairScratch() {
    // One record per pair of the slots, then the padding's: zeros. Nothing is read before
    // the kernel writes it, so a growth neither copies the old records nor grows by a
    // little at a time: on two threads the slot count changes from one plan to the next,
    // and those copies had cost 30-70 us per list build (25,600 / 102,400 disks).
    const std::size_t records = schedule_.slotCount() * kPairBlock + 1;
    const std::size_t doubles = force_record::kDoubles * records;
    resizeDiscarding(pairForce_, doubles, doubles / 4);
    force_record::store(force_record::at(pairForce_.data(), records - 1), 0.0, 0.0, 0.0);
}

void Engine::releaseScratch() {
    list_.releaseGatherTable();
    list_.releaseSpare();
    AlignedBuffer<double>().swap(pairForce_);
    sortGrid_.release();
}

void Engine::computeForces(bool updateHistory, bool kick, bool kickAhead, bool driftAhead) {
    const std::size_t pairs = list_.pairCount();
    if (list_.gatherStart.empty()) {  // after releaseScratch(): derive what it freed
        list_.buildGatherTable(p_.size(), settings_.threads);
        planForcePass();
    }
    const PairInputs in{list_.pairI.data(), list_.pairJ.data(), pairs,        p_.x.data(),
                        p_.y.data(),        p_.vx.data(),       p_.vy.data(), p_.omega.data(),
                        p_.radius.data(),   p_.mass.data(),     box_.lx,      box_.ly,
                        p_.size()};
    const PairOutputs out{pairForce_.data(), list_.history0.data(), list_.history1.data()};
    const std::size_t nb = blocksOf(pairs, kPairBlock);
    blockSums_.assign(nb, PairBlockSums{});
    const auto pairKernel = kernels_.pairForces;
    const EffectSet effects = settings_.effects;
    const ContactParams cp = settings_.contact;
    const std::vector<std::int32_t>& slots = schedule_.blockSlots();
    auto pairBlock = [&](std::size_t b) {
        const std::size_t begin = b * kPairBlock, end = std::min(pairs, begin + kPairBlock);
        PairOutputs at = out;  // this block's forces go to its slot
        const std::size_t slot = static_cast<std::size_t>(slots[b]) * kPairBlock;
        at.force = force_record::at(at.force, slot);
        at.forceBase = begin;
        if (pairKernel)
            pairKernel(cp, in, at, begin, end, updateHistory, blockSums_[b]);
        else
            pairForcesReference(effects, cp, in, at, begin, end, updateHistory, blockSums_[b]);
    };

    const std::size_t n = p_.size();
    const std::size_t chunks = list_.forceChunkCount();
    chunkKinetic_.assign(2 * chunks, 0.0);
    const ForceSumArgs fa{list_.gatherStart.data(),
                          list_.gatherSlots.data(),
                          pairForce_.data(),
                          p_.radius.data(),
                          p_.mass.data(),
                          p_.invMass.data(),
                          p_.invInertia.data(),
                          p_.vx.data(),
                          p_.vy.data(),
                          p_.omega.data(),
                          p_.fx.data(),
                          p_.fy.data(),
                          p_.torque.data(),
                          n,
                          VerletList::forceChunkSize(n),
                          cp.dt,
                          settings_.dragRate,
                          kick,
                          kickAhead,
                          chunkKinetic_.data(),
                          typeTable_ ? p_.type.data() : nullptr,
                          typeTable_ ? &*typeTable_ : nullptr};
    const auto sumFn = kernels_.sumForcesAndKick;
    // Thread t computes the pair blocks of its share of the chunks (split_) and sums each
    // chunk right behind the last block it reads (ForcePassSchedule): the same bits in any
    // order. (One thread runs in place, ThreadTeam.hpp: the two parallel regions of a step
    // had cost ~6% of the comparison scene on one thread.)
    schedule_.beginPass();
    const std::size_t shares = schedule_.shares();
    const bool timed = shares > 1;  // for the balancer; one thread reads no clock
    // The next drift, kicked by this pass and without a remap: no box control moves the
    // box in between.
    KickDriftArgs ahead = kickDriftArgs();
    ahead.kicked = true;
    ahead.scaleX = ahead.scaleY = 1.0;
    if (driftAhead) shareLargest_.assign(shares, 0.0);
    inTeam(settings_.threads, [&](std::size_t first, std::size_t team, auto&&) {
        for (std::size_t u = first; u < shares; u += team) {
            const auto start =
                timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
            schedule_.run(u, pairBlock, [&](std::size_t c) { sumFn(fa, c); });
            // Every block that reads this share's particles precedes its chunks' kicks.
            if (driftAhead) shareLargest_[u] = driftShare(ahead, u);
            if (timed) balancer_.addBusy(u, secondsSince(start));
        }
    });
    sums_ = PairBlockSums{};
    for (const auto& s : blockSums_) sums_ += s;
}

void Engine::step(std::int64_t count) {
    const double listRange = 2.0 * rmax_ + settings_.skin;
    for (std::int64_t s = 0; s < count; ++s) {
        // Velocities ahead in a fixed box: the last force pass ran this drift too
        // (computeForces's driftAhead; no control changes within a call).
        const double maxDisp2 = velocitiesAhead_ && boxFixed()
                                    ? *std::max_element(shareLargest_.begin(), shareLargest_.end())
                                    : drift(kickDriftArgs());
        pendingScale_ = {1.0, 1.0};
        // Positions and build positions move together under the box map, so the
        // displacement is the non-affine part; the affine change of a listed separation
        // is bounded by the box strain since the build times the list range.
        const double boxStrain = std::max(std::fabs(box_.lx / boxAtBuild_.lx - 1.0),
                                          std::fabs(box_.ly / boxAtBuild_.ly - 1.0));
        if (2.0 * std::sqrt(maxDisp2) + boxStrain * listRange > settings_.skin) rebuildList();
        // Inside step() the velocities may stay half a kick ahead until the next drift;
        // the last step leaves them at the full step.
        velocitiesAhead_ = s + 1 < count;
        // With the box fixed the next drift needs nothing from the box controls, and the
        // force pass runs it too, each thread its share once the share's chunks are
        // summed: one parallel region per step instead of two, and a thread done early
        // drifts instead of waiting (the packing at 25,600 disks on two threads 5.97 ->
        // 5.77 ns per particle-step; inside the force sum's loop instead, chunk by chunk,
        // it had made 1,638,400 slower).
        computeForces(true, true, velocitiesAhead_, velocitiesAhead_ && boxFixed());
        if (balancer_.endPass(split_)) planForcePassAgain();
        ++step_;
        time_ += settings_.contact.dt;
        applyBoxControls();
    }
    // Outside step() positions are always those of the box.
    if (pendingScale_[0] != 1.0 || pendingScale_[1] != 1.0) {
        scalePositions(pendingScale_[0], pendingScale_[1]);
        pendingScale_ = {1.0, 1.0};
    }
}

KickDriftArgs Engine::kickDriftArgs() {
    return KickDriftArgs{
        p_.x.data(),       p_.y.data(),          p_.vx.data(),     p_.vy.data(),
        p_.omega.data(),   p_.fx.data(),         p_.fy.data(),     p_.torque.data(),
        p_.invMass.data(), p_.invInertia.data(), p_.xBuild.data(), p_.yBuild.data(),
        p_.size(),         settings_.contact.dt, pendingScale_[0], pendingScale_[1],
        velocitiesAhead_};
}

double Engine::driftShare(const KickDriftArgs& ka, std::size_t share) {
    const std::size_t chunk = VerletList::forceChunkSize(ka.n);
    const std::size_t begin = std::min(ka.n, split_[share] * chunk);
    const std::size_t end = std::min(ka.n, split_[share + 1] * chunk);
    return begin < end ? kernels_.kickDrift(ka, begin, end) : 0.0;
}

double Engine::drift(const KickDriftArgs& ka) {
    const std::size_t shares = split_.size() - 1;
    if (shares == 1) return driftShare(ka, 0);
    // Each share drifts the particles of its force chunks, which its thread reads next;
    // the largest displacement is a max, exact in any order.
    shareLargest_.assign(shares, 0.0);
    inTeam(settings_.threads, [&](std::size_t first, std::size_t team, auto&&) {
        for (std::size_t u = first; u < shares; u += team) {
            const auto start = std::chrono::steady_clock::now();
            shareLargest_[u] = driftShare(ka, u);
            balancer_.addBusy(u, secondsSince(start));
        }
    });
    return *std::max_element(shareLargest_.begin(), shareLargest_.end());
}

void Engine::setThreadShares(std::span<const double> weights) {
    balancer_.setWeights(weights);
    planForcePassAgain();
}

void Engine::planForcePassAgain() {
    // The gather table points at the old split's slots: derive it again from the list.
    list_.buildGatherTable(p_.size(), settings_.threads);
    planForcePass();
}

void Engine::scalePositions(double fx, double fy) {
    double *const x = p_.x.data(), *const y = p_.y.data();
    double *const xb = p_.xBuild.data(), *const yb = p_.yBuild.data();
    const std::size_t n = p_.size(), blocks = blocksOf(n, kScaleBlock);
    // Both axes in one parallel pass, elementwise (exact for any split) and the same
    // products as kickDrift's deferred remap.
    parallelFor(settings_.threads, blocks, [&](std::size_t b) {
        for (std::size_t i = b * kScaleBlock; i < std::min(n, (b + 1) * kScaleBlock); ++i) {
            x[i] *= fx;
            xb[i] *= fx;
            y[i] *= fy;
            yb[i] *= fy;
        }
    });
}

double Engine::kineticNormalStress(int axis) const {
    double sum = 0.0;  // chunk partial sums of the force pass, in chunk order
    for (std::size_t c = 0; 2 * c < chunkKinetic_.size(); ++c)
        sum += chunkKinetic_[2 * c + static_cast<std::size_t>(axis)];
    return -sum / box_.area();
}

void Engine::applyBoxControls() {
    const double area = box_.area();
    const double stress[2] = {-sums_.wxx / area, -sums_.wyy / area};
    double factors[2] = {1.0, 1.0};
    for (int axis = 0; axis < 2; ++axis) {
        const AxisControl& c = controls_[static_cast<std::size_t>(axis)];
        const double length = axis == 0 ? box_.lx : box_.ly;
        if (c.mode == AxisMode::StrainRate) {
            const double target = c.referenceLength * (1.0 + c.rate * (time_ - c.referenceTime));
            factors[axis] = target / length;
        } else if (c.mode == AxisMode::Stress) {
            double sigma = stress[axis];
            if (settings_.kineticInBarostat) sigma += kineticNormalStress(axis);
            const double target = c.targetAt(time_);
            const double arg = 1.0 - settings_.contact.dt / c.period * (sigma - target) / c.modulus;
            if (!(arg > 0.0))
                throw RunError("barostat on axis " + std::string(axis == 0 ? "x" : "y") +
                               " asked for a non-positive dilation at step " +
                               std::to_string(step_) + ": stress " + std::to_string(sigma) +
                               " far from target " + std::to_string(target) +
                               " (raise period or modulus)");
            factors[axis] = std::cbrt(arg);
        }
    }
    if (factors[0] == 1.0 && factors[1] == 1.0) return;
    // The box changes now, its particles in the next kick-drift (or at the end of step()):
    // one pass over the positions fewer per step. Nothing reads them in between.
    box_.lx *= factors[0];
    box_.ly *= factors[1];
    pendingScale_ = {factors[0], factors[1]};
    // A prescribed length is set exactly, so it never drifts by round-off.
    for (int axis = 0; axis < 2; ++axis) {
        const AxisControl& c = controls_[static_cast<std::size_t>(axis)];
        if (c.mode == AxisMode::StrainRate && factors[axis] != 1.0)
            (axis == 0 ? box_.lx : box_.ly) =
                c.referenceLength * (1.0 + c.rate * (time_ - c.referenceTime));
    }
}

Observables Engine::observe() const {
    Observables o;
    o.step = step_;
    o.time = time_;
    o.lx = box_.lx;
    o.ly = box_.ly;
    const double area = box_.area();
    o.sxx = -sums_.wxx / area;
    o.syy = -sums_.wyy / area;
    o.sxy = -sums_.wxy / area;
    o.contacts = sums_.contacts;
    o.sliding = sums_.sliding;
    o.meanOverlap = sums_.contacts > 0 ? sums_.overlap / sums_.contacts : 0.0;
    // Fixed-block sums over the threads, added in block order: the same bits for any
    // thread count.
    struct BlockSums {
        double xx, yy, xy, ek, er;
    };
    const std::size_t n = p_.size(), blocks = blocksOf(n, kParticleBlock);
    std::vector<BlockSums> partial(blocks);
    parallelFor(settings_.threads, blocks, [&](std::size_t b) {
        double bxx = 0, byy = 0, bxy = 0, ber = 0;
        for (std::size_t i = b * kParticleBlock; i < std::min(n, (b + 1) * kParticleBlock); ++i) {
            const double m = p_.mass[i];
            bxx += m * p_.vx[i] * p_.vx[i];
            byy += m * p_.vy[i] * p_.vy[i];
            bxy += m * p_.vx[i] * p_.vy[i];
            ber += p_.omega[i] * p_.omega[i] / p_.invInertia[i];
        }
        partial[b] = BlockSums{bxx, byy, bxy, 0.5 * (bxx + byy), ber};
    });
    double kxx = 0, kyy = 0, kxy = 0, ekin = 0, erot = 0;
    for (const BlockSums& b : partial)
        kxx += b.xx, kyy += b.yy, kxy += b.xy, ekin += b.ek, erot += 0.5 * b.er;
    o.kxx = -kxx / area;
    o.kyy = -kyy / area;
    o.kxy = -kxy / area;
    o.ekin = ekin;
    o.erot = erot;
    return o;
}

}  // namespace grains
