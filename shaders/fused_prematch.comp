#version 450
// fusedPrematchCosts: prematch_costs.glsl with the second binary cost blended in.
#extension GL_GOOGLE_include_directive : require
#define FUSED 1
#include "prematch_costs.glsl"
