#version 450
// prematchCosts: the body is prematch_costs.glsl, shared with fused_prematch.comp.
#extension GL_GOOGLE_include_directive : require
#include "prematch_costs.glsl"
