#!/usr/bin/env python3
"""Prints the canonical effect sets of kernels/EffectSet.hpp (for its X-macros)."""
def canonical(bits):
    friction, tdrag, _, rotation, _, coulomb, history = [(bits >> k) & 1 for k in range(7)]
    if not friction and (coulomb or history):
        return False
    return not (rotation and not (friction or tdrag))

if __name__ == "__main__":
    sets = [b for b in range(128) if canonical(b)]
    print("without LAMMPS conventions:", [b for b in sets if b < 32])
    print("with LAMMPS conventions:", [b for b in sets if b >= 32])
