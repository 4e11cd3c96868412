#include "core/ParticleStore.hpp"

#include <numbers>

namespace grains {

void ParticleStore::resize(std::size_t n) {
    auto zeros = [n](auto& v) {
        reserveResident(v, n);
        v.assign(n, 0);
    };
    for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &invMass,
                    &invInertia, &xBuild, &yBuild})
        zeros(*v);
    for (auto* v : {&imageX, &imageY, &type}) zeros(*v);
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::int32_t>(i);
}

void ParticleStore::setMassesFromRadii(double density, double inertiaFactor) {
    for (std::size_t i = 0; i < size(); ++i) {
        const double r = radius[i];
        mass[i] = density * std::numbers::pi * r * r;
        invMass[i] = 1.0 / mass[i];
        invInertia[i] = 1.0 / (inertiaFactor * mass[i] * r * r);
    }
}

namespace {
template <class V>
void permuteArray(V& v, std::span<const std::int32_t> order) {
    V out;
    reserveResident(out, v.size());  // fresh memory at every re-sort
    out.resize(v.size());
    for (std::size_t s = 0; s < order.size(); ++s) out[s] = v[static_cast<std::size_t>(order[s])];
    v.swap(out);
}
}  // namespace

void ParticleStore::permute(std::span<const std::int32_t> order) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &fx, &fy, &torque, &radius, &mass, &invMass,
                    &invInertia, &xBuild, &yBuild})
        permuteArray(*v, order);
    for (auto* v : {&imageX, &imageY, &id, &type}) permuteArray(*v, order);
}

std::vector<std::int32_t> ParticleStore::slotOfId() const {
    std::vector<std::int32_t> slot(size());
    for (std::size_t s = 0; s < size(); ++s)
        slot[static_cast<std::size_t>(id[s])] = static_cast<std::int32_t>(s);
    return slot;
}

}  // namespace grains
