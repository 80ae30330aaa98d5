// Small vector type and ray-primitive intersections shared by the synthetic renderers (internal to
// host/synth). Ground frame: X right, Y up, Z forward.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

namespace msstereo::synth {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(Vec3 a, double k) {
  return {a.x * k, a.y * k, a.z * k};
}
inline double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) {
  return std::sqrt(dot(a, a));
}
inline Vec3 normalized(Vec3 a) {
  return a * (1.0 / length(a));
}

/// Axis-aligned box.
struct Box {
  Vec3 lo, hi;
};

/// Slab test; on a hit returns the entry distance and the entered face's axis (0 x, 1 y, 2 z) and
/// outward sign. A ray starting inside the box does not hit it.
inline bool hitBox(const Box& b, Vec3 o, Vec3 d, double& t, int& axis, double& sign) {
  const double lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-15) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - oo[a]) / dd[a], t1 = (hi[a] - oo[a]) / dd[a];
    double s = -1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      s = 1.0;
    }
    if (t0 > t_near) {
      t_near = t0;
      axis = a;
      sign = s;
    }
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return false;
  }
  if (t_near <= 0.0) return false;
  t = t_near;
  return true;
}

inline Vec3 axisNormal(int axis, double sign) {
  return axis == 0 ? Vec3{sign, 0, 0} : axis == 1 ? Vec3{0, sign, 0} : Vec3{0, 0, sign};
}

/// Moller-Trumbore against the triangle v0, v0 + e1, v0 + e2; `u` and `v` are the barycentric
/// weights of the second and third corner.
inline bool hitTriangle(Vec3 v0, Vec3 e1, Vec3 e2, Vec3 o, Vec3 d, double& t, double& u,
                        double& v) {
  const Vec3 pvec = cross(d, e2);
  const double det = dot(e1, pvec);
  if (std::abs(det) < 1e-14) return false;
  const double inv = 1.0 / det;
  const Vec3 tvec = o - v0;
  u = dot(tvec, pvec) * inv;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qvec = cross(tvec, e1);
  v = dot(d, qvec) * inv;
  if (v < 0.0 || u + v > 1.0) return false;
  t = dot(e2, qvec) * inv;
  return t > 0.0;
}

/// Nearest hit of a vertical cylinder (axis through (cx, cz), radius r, from y0 to y1, closed
/// with a top cap) that the ray enters from outside. `cap` tells whether the top was hit.
inline bool hitVerticalCylinder(double cx, double cz, double r, double y0, double y1, Vec3 o,
                                Vec3 d, double& t, bool& cap) {
  const double ox = o.x - cx, oz = o.z - cz;
  const double a = d.x * d.x + d.z * d.z;
  const double b = ox * d.x + oz * d.z;
  const double c = ox * ox + oz * oz - r * r;
  cap = false;
  if (a > 1e-18) {
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double t0 = (-b - std::sqrt(disc)) / a;
    if (t0 > 0) {
      const double y = o.y + t0 * d.y;
      if (y >= y0 && y <= y1) {
        t = t0;
        return true;
      }
    }
  }
  // Seen from above, the ray may enter through the top.
  if (d.y < 0 && o.y > y1) {
    const double tc = (y1 - o.y) / d.y;
    const double px = o.x + tc * d.x - cx, pz = o.z + tc * d.z - cz;
    if (px * px + pz * pz <= r * r) {
      t = tc;
      cap = true;
      return true;
    }
  }
  return false;
}

}  // namespace msstereo::synth
