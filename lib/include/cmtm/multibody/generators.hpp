// Built-in model generators, addressable wherever a model is accepted (see model_source.hpp):
//   serial:N     N revolute joints, the paper's benchmark arm (random seeded axes, offsets, inertias)
//   spherical:N  N spherical joints in a chain (paper §6.3 uses N = 5, 15 DOF)
//   humanoid     free-floating base, two 6-DOF legs, torso yaw, 2-DOF neck, two 7-DOF arms with spherical
//                shoulders, a fixed camera link; 35 DOF, about 40 kg (HRP-4-like); the seed jitters inertias by 5%
//   tree:N       random branching tree of N links: revolute, prismatic, spherical and fixed joints
// `param` selects the parameterization of spherical and free joints.
#pragma once

#include <cstdint>

#include "cmtm/multibody/model.hpp"

namespace cmtm {

Model makeSerialArm(int n, std::uint64_t seed);
Model makeSphericalArm(int n, std::uint64_t seed, Parameterization param = Parameterization::Coordinates);
Model makeHumanoid(std::uint64_t seed, Parameterization param = Parameterization::Coordinates);
Model makeRandomTree(int n, std::uint64_t seed, Parameterization param = Parameterization::Coordinates);

}  // namespace cmtm
