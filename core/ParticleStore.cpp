#include "core/ParticleStore.hpp"

#include <array>
#include <bit>
#include <cstdint>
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

std::optional<TypeTable> typeTableOf(const ParticleStore& p) {
    TypeTable table;
    std::array<bool, TypeTable::kTypes> seen{};
    const auto same = [](double a, double b) {
        return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
    };
    for (std::size_t i = 0; i < p.size(); ++i) {
        const std::int32_t t = p.type[i];
        if (t < 0 || static_cast<std::size_t>(t) >= TypeTable::kTypes) return std::nullopt;
        const auto k = static_cast<std::size_t>(t);
        if (!seen[k]) {
            seen[k] = true;
            table.radius[k] = p.radius[i], table.mass[k] = p.mass[i];
            table.invMass[k] = p.invMass[i], table.invInertia[k] = p.invInertia[i];
        } else if (!same(table.radius[k], p.radius[i]) || !same(table.mass[k], p.mass[i]) ||
                   !same(table.invMass[k], p.invMass[i]) ||
                   !same(table.invInertia[k], p.invInertia[i])) {
            return std::nullopt;
        }
    }
    return table;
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
