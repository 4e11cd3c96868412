#pragma once
#include <cmath>
// How one axis of the box moves: held fixed, deformed at a prescribed engineering strain
// rate, or driven by a Berendsen barostat towards a target stress (tension positive).

namespace grains {

enum class AxisMode { Fixed, StrainRate, Stress };

struct AxisControl {
    AxisMode mode = AxisMode::Fixed;
    // StrainRate: L(t) = referenceLength * (1 + rate * (t - referenceTime)), as LAMMPS's
    // fix deform erate. The engine sets the reference when the control is installed.
    double rate = 0.0;
    double referenceLength = 0.0;
    double referenceTime = 0.0;
    // Stress: each step L *= (1 - dt/period * (sigma - target(t))/modulus)^(1/3), LAMMPS's
    // press/berendsen with p = -sigma (its 1/3 exponent kept in 2D, so periods carry over),
    // target(t) = target + targetRate (t - t0) + amplitude sin(omega (t - t0)).
    double target = 0.0;
    double targetRate = 0.0;
    double amplitude = 0.0;
    double omega = 0.0;
    double period = 1.0;
    double modulus = 1.0;

    static AxisControl fixed() { return {}; }
    static AxisControl strainRate(double rate) {
        AxisControl c;
        c.mode = AxisMode::StrainRate;
        c.rate = rate;
        return c;
    }
    static AxisControl stress(double target, double period, double modulus) {
        AxisControl c;
        c.mode = AxisMode::Stress;
        c.target = target;
        c.period = period;
        c.modulus = modulus;
        return c;
    }
    double targetAt(double t) const {
        const double s = t - referenceTime;
        return target + targetRate * s + (amplitude != 0.0 ? amplitude * std::sin(omega * s) : 0.0);
    }
};

}  // namespace grains
