// CPU z-buffer renderer: see render.h and README.md in this folder.
//
// How each primitive is drawn (all against one float z-buffer of camera-frame z):
//  - floor (z = 0): per pixel, 1/z is affine in (u, v) for a plane, so z is exact;
//  - box faces and target plates: convex polygons clipped in camera space (near plane and a
//    guard band around the image), projected, snapped to 1/256 px and split into triangles;
//    coverage by integer edge functions at pixel centres with the top-left rule, so two
//    triangles sharing an edge never both cover, and never both miss, a pixel centre. Depth
//    and plate coordinates are not interpolated from the (snapped) vertices but evaluated
//    from the face's plane equation (perspective-correct: 1/z and s/z are affine in u, v),
//    so they are exact at every pixel centre;
//  - target dots: a plate pixel is a dot pixel when its ray hits the plate inside the dot's
//    circle (true circles on the plane, no tessellation);
//  - vertical cylinders and spheres: analytic ray intersection (cylinder: side, then caps)
//    per pixel inside the projected bounding box, so silhouettes and depth are exact (no
//    facets).
#include "render.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace ms::render {

namespace {

constexpr int kSubBits = 8;  // fixed-point sub-pixel precision of projected vertices
constexpr int64_t kSub = int64_t{1} << kSubBits;
constexpr double kGuardPx = 8.0;        // polygons are clipped this far outside the image
constexpr float kTargetTieM = 1e-3f;    // a target wins depth ties within this (flush on walls)
constexpr int kMaxImageSide = 1 << 14;  // larger sizes are refused (empty frame)

bool finite3(const Eigen::Vector3d& v) {
  return v.allFinite();
}

// floor division / ceiling division for signed 64-bit integers, b > 0.
int64_t floorDiv(int64_t a, int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
int64_t ceilDiv(int64_t a, int64_t b) {
  return -floorDiv(-a, b);
}

// Affine function of the pixel coordinates: f(i, j) = a*i + b*j + c.
struct Affine {
  double a = 0, b = 0, c = 0;
  double at(double i, double j) const { return a * i + b * j + c; }
};

struct Ctx {
  int W = 0, H = 0;
  double fx = 1, fy = 1, cx = 0, cy = 0;
  Eigen::Matrix3d R;   // world_R_cam
  Eigen::Matrix3d Rt;  // cam_R_world
  Eigen::Vector3d t;   // optical centre, world
  double znear = 0.01;
  float* z = nullptr;  // W*H z-buffer, +inf = empty
  cv::Mat* rgb = nullptr;

  Eigen::Vector3d toCam(const Eigen::Vector3d& w) const { return Rt * (w - t); }
  // v . ray(i, j) with ray(i, j) = ((i - cx)/fx, (j - cy)/fy, 1), the camera-frame ray whose
  // z is 1, so a hit at ray parameter s has camera depth s.
  Affine dotRay(const Eigen::Vector3d& v) const {
    return {v.x() / fx, v.y() / fy, v.z() - v.x() * cx / fx - v.y() * cy / fy};
  }
  bool shading = false;
  std::vector<double> colS;     // per-column scratch (cylinders, level camera)
  std::vector<cv::Vec3b> colC;  // per-column scratch colours
  /// Colour lit by a fixed directional light (only when shading is on): ambient 0.55 plus
  /// diffuse 0.45 * max(0, n . L), n the world unit normal.
  cv::Vec3b shaded(const cv::Vec3b& rgb, const Eigen::Vector3d& n) const {
    if (!shading) return rgb;
    static const Eigen::Vector3d L = Eigen::Vector3d(0.45, 0.3, 0.84).normalized();
    const double f = 0.55 + 0.45 * std::max(0.0, n.dot(L));
    return cv::Vec3b(static_cast<uint8_t>(rgb[0] * f + 0.5), static_cast<uint8_t>(rgb[1] * f + 0.5),
                     static_cast<uint8_t>(rgb[2] * f + 0.5));
  }
  void put(int idx, float zz, const cv::Vec3b& c) {
    z[idx] = zz;
    uint8_t* p = rgb->data + 3 * static_cast<size_t>(idx);
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
};

// ---- convex polygon clipping in camera space -----------------------------------------

struct Poly {
  static constexpr int kMax = 16;
  Eigen::Vector3d v[kMax];
  int n = 0;
};

// Keeps the part where f(X) = p.dot(X) >= 0. The intersection point of an edge is always
// computed from its inside end towards its outside end, so the two faces sharing an edge
// (which traverse it in opposite directions) get bit-identical clipped vertices.
void clip(const Poly& in, const Eigen::Vector3d& p, Poly* out) {
  out->n = 0;
  if (in.n == 0) return;
  for (int k = 0; k < in.n; ++k) {
    const Eigen::Vector3d& a = in.v[k];
    const Eigen::Vector3d& b = in.v[(k + 1) % in.n];
    const double fa = p.dot(a), fb = p.dot(b);
    const bool ina = fa >= 0, inb = fb >= 0;
    if (ina && out->n < Poly::kMax) out->v[out->n++] = a;
    if (ina != inb && out->n < Poly::kMax) {
      const Eigen::Vector3d& i = ina ? a : b;
      const Eigen::Vector3d& o = ina ? b : a;
      const double fi = ina ? fa : fb, fo = ina ? fb : fa;
      out->v[out->n++] = i + (o - i) * (fi / (fi - fo));
    }
  }
}

// Clips against z >= znear and the guard band around the image: -G <= u <= W-1+G,
// -G <= v <= H-1+G. The result is in *out.
bool clipToFrustum(const Ctx& c, const Poly& in, Poly* out) {
  Poly a, b;
  // near: z - znear >= 0 is affine; shift the polygon so the plane passes the origin.
  const Eigen::Vector3d shift(0, 0, c.znear);
  a.n = in.n;
  for (int k = 0; k < in.n; ++k) a.v[k] = in.v[k] - shift;
  clip(a, Eigen::Vector3d(0, 0, 1), &b);
  for (int k = 0; k < b.n; ++k) b.v[k] += shift;
  const double G = kGuardPx;
  // u >= -G  <=>  fx*x + (cx + G)*z >= 0 ; u <= W-1+G <=> (W-1+G-cx)*z - fx*x >= 0.
  const Eigen::Vector3d planes[4] = {
      {c.fx, 0, c.cx + G},
      {-c.fx, 0, c.W - 1 + G - c.cx},
      {0, c.fy, c.cy + G},
      {0, -c.fy, c.H - 1 + G - c.cy},
  };
  clip(b, planes[0], &a);
  clip(a, planes[1], &b);
  clip(b, planes[2], &a);
  clip(a, planes[3], out);
  return out->n >= 3;
}

// ---- triangle rasterization ------------------------------------------------------------

struct Pt {
  int64_t x, y;  // fixed point, kSub per pixel, pixel centre (i, j) at (i*kSub, j*kSub)
};

// Calls frag(i, j) for every pixel centre covered by the triangle under the top-left rule.
// Each row is an exact integer span (no per-pixel edge tests).
template <class Frag>
void rasterTriangle(const Ctx& c, Pt p0, Pt p1, Pt p2, Frag&& frag) {
  int64_t area = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
  if (area == 0) return;
  if (area < 0) std::swap(p1, p2);
  const Pt v[3] = {p0, p1, p2};
  int64_t minx = std::min({p0.x, p1.x, p2.x}), maxx = std::max({p0.x, p1.x, p2.x});
  int64_t miny = std::min({p0.y, p1.y, p2.y}), maxy = std::max({p0.y, p1.y, p2.y});
  const int i0 = static_cast<int>(std::max<int64_t>(0, ceilDiv(minx, kSub)));
  const int i1 = static_cast<int>(std::min<int64_t>(c.W - 1, floorDiv(maxx, kSub)));
  const int j0 = static_cast<int>(std::max<int64_t>(0, ceilDiv(miny, kSub)));
  const int j1 = static_cast<int>(std::min<int64_t>(c.H - 1, floorDiv(maxy, kSub)));
  if (i0 > i1 || j0 > j1) return;
  // Edge a->b: E(p) = dx*(py - ay) - dy*(px - ax) > 0 inside. Top-left edges (dy < 0, or
  // dy == 0 and dx > 0, in y-down coordinates) also own the points with E == 0.
  int64_t dx[3], dy[3], ax[3], ay[3], nb[3];
  for (int k = 0; k < 3; ++k) {
    const Pt& a = v[k];
    const Pt& b = v[(k + 1) % 3];
    dx[k] = b.x - a.x;
    dy[k] = b.y - a.y;
    ax[k] = a.x;
    ay[k] = a.y;
    nb[k] = (dy[k] < 0 || (dy[k] == 0 && dx[k] > 0)) ? 0 : 1;
  }
  for (int j = j0; j <= j1; ++j) {
    int64_t lo = i0, hi = i1;
    const int64_t py = int64_t{j} * kSub;
    for (int k = 0; k < 3 && lo <= hi; ++k) {
      // E(i) = e0 + i*step, need E(i) >= nb.
      const int64_t e0 = dx[k] * (py - ay[k]) + dy[k] * ax[k];
      const int64_t step = -dy[k] * kSub;
      if (step > 0) {
        lo = std::max(lo, ceilDiv(nb[k] - e0, step));
      } else if (step < 0) {
        hi = std::min(hi, floorDiv(e0 - nb[k], -step));
      } else if (e0 < nb[k]) {
        hi = lo - 1;
      }
    }
    for (int64_t i = lo; i <= hi; ++i) frag(static_cast<int>(i), j);
  }
}

// Rasterizes a convex camera-space polygon (already on one plane) after clipping.
template <class Frag>
void rasterPolygon(const Ctx& c, const Poly& face, Frag&& frag) {
  Poly poly;
  if (!clipToFrustum(c, face, &poly)) return;
  Pt p[Poly::kMax];
  for (int k = 0; k < poly.n; ++k) {
    const Eigen::Vector3d& X = poly.v[k];
    const double u = c.fx * X.x() / X.z() + c.cx;
    const double w = c.fy * X.y() / X.z() + c.cy;
    p[k] = {static_cast<int64_t>(std::llround(u * kSub)),
            static_cast<int64_t>(std::llround(w * kSub))};
  }
  for (int k = 1; k + 1 < poly.n; ++k) rasterTriangle(c, p[0], p[k], p[k + 1], frag);
}

// 1/z over the image for the camera-frame plane n.X = d (d != 0).
Affine inverseDepth(const Ctx& c, const Eigen::Vector3d& n_c, double d) {
  Affine a = c.dotRay(n_c);
  a.a /= d;
  a.b /= d;
  a.c /= d;
  return a;
}

// ---- primitives ----------------------------------------------------------------------

// Clears the buffers to the background and draws the floor in the same pass (it is the
// first primitive, so no depth test is needed).
void drawBackgroundAndFloor(Ctx& c, bool floor, const cv::Vec3b& floor_rgb,
                            const cv::Vec3b& bg_rgb) {
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const double h = c.t.z();
  // Camera on or below the floor: the floor is not seen from above, not drawn.
  if (!floor || !(h > 0)) {
    c.rgb->setTo(cv::Scalar(bg_rgb[0], bg_rgb[1], bg_rgb[2]));
    std::fill(c.z, c.z + static_cast<size_t>(c.W) * c.H, kInf);
    return;
  }
  // World z of camera ray (i, j) at depth s: h + s * (R.row(2) . ray) = 0.
  const Eigen::Vector3d up_c = c.R.row(2).transpose();  // world z axis in camera frame
  Affine inv = c.dotRay(up_c);                          // 1/z = -(up_c . ray)/h
  inv.a /= -h;
  inv.b /= -h;
  inv.c /= -h;
  const double minInv = 1e-6;  // nearer than 1e6 m
  const double maxInv = 1.0 / c.znear;
  for (int j = 0; j < c.H; ++j) {
    const double rowc = inv.b * j + inv.c;
    float* zr = c.z + static_cast<size_t>(j) * c.W;
    uint8_t* pr = c.rgb->ptr<uint8_t>(j);
    if (inv.a == 0) {  // level camera (no roll): the whole row is at one depth
      const bool hit = rowc > minInv && rowc < maxInv;
      const float zz = hit ? static_cast<float>(1.0 / rowc) : kInf;
      const cv::Vec3b col = hit ? floor_rgb : bg_rgb;
      std::fill(zr, zr + c.W, zz);
      for (int i = 0; i < c.W; ++i) {
        pr[3 * i] = col[0];
        pr[3 * i + 1] = col[1];
        pr[3 * i + 2] = col[2];
      }
      continue;
    }
    for (int i = 0; i < c.W; ++i) {
      const double iz = inv.a * i + rowc;
      const bool hit = iz > minInv && iz < maxInv;
      zr[i] = hit ? static_cast<float>(1.0 / iz) : kInf;
      const cv::Vec3b& col = hit ? floor_rgb : bg_rgb;
      pr[3 * i] = col[0];
      pr[3 * i + 1] = col[1];
      pr[3 * i + 2] = col[2];
    }
  }
}

void drawBox(Ctx& c, const Box& b) {
  if (!finite3(b.center) || !finite3(b.size) || !std::isfinite(b.yaw)) return;
  if (!(b.size.x() > 0 && b.size.y() > 0 && b.size.z() > 0)) return;
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = 0.5 * b.size;
  // The 8 corners, computed once so the faces sharing an edge use bit-identical vertices
  // (bit 0/1/2 of the index: +x/+y/+z half of the box frame).
  Eigen::Vector3d corner[8];
  for (int q = 0; q < 8; ++q)
    corner[q] =
        c.toCam(b.center + Rb * Eigen::Vector3d((q & 1) ? h.x() : -h.x(), (q & 2) ? h.y() : -h.y(),
                                                (q & 4) ? h.z() : -h.z()));
  // Faces: axis k, sign s; the corners with bit k set (s > 0) or clear, in cyclic order
  // over the other two axes.
  for (int k = 0; k < 3; ++k) {
    for (int s = -1; s <= 1; s += 2) {
      const Eigen::Vector3d n_w = Rb.col(k) * s;
      const Eigen::Vector3d fc = b.center + n_w * h[k];  // face centre
      if (n_w.dot(c.t - fc) <= 0) continue;              // back face (or camera in plane)
      const int bk = s > 0 ? (1 << k) : 0, b1 = 1 << ((k + 1) % 3), b2 = 1 << ((k + 2) % 3);
      Poly poly;
      poly.n = 4;
      poly.v[0] = corner[bk];
      poly.v[1] = corner[bk | b1];
      poly.v[2] = corner[bk | b1 | b2];
      poly.v[3] = corner[bk | b2];
      const Eigen::Vector3d n_c = c.Rt * n_w;
      const double d = n_c.dot(c.toCam(fc));
      if (!(std::abs(d) > 1e-12)) continue;
      const Affine inv = inverseDepth(c, n_c, d);
      const cv::Vec3b rgb = c.shaded(b.rgb, n_w);
      rasterPolygon(c, poly, [&](int i, int j) {
        const double iz = inv.at(i, j);
        if (!(iz > 0)) return;
        const float zz = static_cast<float>(1.0 / iz);
        const int idx = j * c.W + i;
        if (zz < c.z[idx]) c.put(idx, zz, rgb);
      });
    }
  }
}

// Pixel rectangle containing the projection of the world AABB [lo, hi]. Returns false when
// it is entirely behind the near plane or off the image; the whole image when the box
// straddles the near plane (its projection is unbounded).
bool screenBounds(const Ctx& c, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int* i0,
                  int* i1, int* j0, int* j1) {
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  int front = 0;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d w((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(),
                            (k & 4) ? hi.z() : lo.z());
    const Eigen::Vector3d X = c.toCam(w);
    if (X.z() > c.znear) {
      ++front;
      const double u = c.fx * X.x() / X.z() + c.cx, v = c.fy * X.y() / X.z() + c.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  }
  *i0 = 0;
  *i1 = c.W - 1;
  *j0 = 0;
  *j1 = c.H - 1;
  if (front == 0) return false;
  if (front < 8) return true;
  *i0 = static_cast<int>(std::max(0.0, std::floor(umin)));
  *i1 = static_cast<int>(std::min<double>(c.W - 1, std::ceil(umax)));
  *j0 = static_cast<int>(std::max(0.0, std::floor(vmin)));
  *j1 = static_cast<int>(std::min<double>(c.H - 1, std::ceil(vmax)));
  return *i0 <= *i1 && *j0 <= *j1;
}

void drawCylinder(Ctx& c, const Cylinder& cy) {
  if (!finite3(cy.base) || !std::isfinite(cy.radius) || !std::isfinite(cy.height)) return;
  if (!(cy.radius > 0 && cy.height > 0)) return;
  const double r = cy.radius, zb = cy.base.z(), zt = cy.base.z() + cy.height;
  const double ox = c.t.x() - cy.base.x(), oy = c.t.y() - cy.base.y(), oz = c.t.z();
  const double cc = ox * ox + oy * oy - r * r;
  if (cc <= 0 && oz >= zb && oz <= zt) return;  // camera inside the cylinder: skip it
  int i0, i1, j0, j1;
  if (!screenBounds(c, Eigen::Vector3d(cy.base.x() - r, cy.base.y() - r, zb),
                    Eigen::Vector3d(cy.base.x() + r, cy.base.y() + r, zt), &i0, &i1, &j0, &j1))
    return;
  const cv::Vec3b capTop = c.shaded(cy.rgb, Eigen::Vector3d(0, 0, 1));
  const cv::Vec3b capBottom = c.shaded(cy.rgb, Eigen::Vector3d(0, 0, -1));
  // World direction of camera ray (i, j) (camera z component 1, so parameter = depth).
  const Eigen::Vector3d Di = c.R.col(0) / c.fx, Dj = c.R.col(1) / c.fy;
  const Eigen::Vector3d D0 = c.R.col(2) - Di * c.cx - Dj * c.cy;
  const double r2 = r * r;
  constexpr double kNone = std::numeric_limits<double>::infinity();
  const bool capSeen = oz > zt || oz < zb;
  const double zcap = oz > zt ? zt : zb;
  if (Dj.x() == 0 && Dj.y() == 0 && cc > 0) {
    // Level camera (image columns are vertical in the world): the horizontal ray direction,
    // hence the side entry depth and its shade, depends on the column only. A column whose
    // ray misses the circle cannot hit a cap either (caps lie inside the infinite cylinder).
    double* colS = c.colS.data();
    cv::Vec3b* colC = c.colC.data();
    int a0 = i1 + 1, a1 = i0 - 1;
    for (int i = i0; i <= i1; ++i) {
      const double dx = D0.x() + Di.x() * i, dy = D0.y() + Di.y() * i;
      const double a = dx * dx + dy * dy, bh = ox * dx + oy * dy, disc = bh * bh - a * cc;
      colS[i] = kNone;
      if (!(a > 0 && disc >= 0 && bh < 0)) continue;
      const double sd = (-bh - std::sqrt(disc)) / a;
      colS[i] = sd;
      colC[i] = c.shaded(cy.rgb, Eigen::Vector3d((ox + sd * dx) / r, (oy + sd * dy) / r, 0));
      a0 = std::min(a0, i);
      a1 = std::max(a1, i);
    }
    const cv::Vec3b& capC = oz > zt ? capTop : capBottom;
    for (int j = j0; j <= j1; ++j) {
      const double dzRow = D0.z() + Dj.z() * j;
      for (int i = a0; i <= a1; ++i) {
        const double sd = colS[i];
        if (sd == kNone) continue;
        const double dz = dzRow + Di.z() * i;
        const double zh = oz + sd * dz;
        double best = kNone;
        const cv::Vec3b* col = &colC[i];
        if (zh >= zb && zh <= zt) {
          best = sd;
        } else if (capSeen && dz != 0) {
          const double s = (zcap - oz) / dz;
          const double px = ox + s * (D0.x() + Di.x() * i), py = oy + s * (D0.y() + Di.y() * i);
          if (s > 0 && px * px + py * py <= r2) {
            best = s;
            col = &capC;
          }
        }
        if (best > c.znear && best < kNone) {
          const float zz = static_cast<float>(best);
          const int idx = j * c.W + i;
          if (zz < c.z[idx]) c.put(idx, zz, *col);
        }
      }
    }
    return;
  }
  for (int j = j0; j <= j1; ++j) {
    const Eigen::Vector3d Drow = D0 + Dj * j;
    for (int i = i0; i <= i1; ++i) {
      const double dx = Drow.x() + Di.x() * i, dy = Drow.y() + Di.y() * i,
                   dz = Drow.z() + Di.z() * i;
      double best = kNone;
      bool side = false;
      // Side: |o + s d|_xy = r, entry root (camera outside radially).
      const double a = dx * dx + dy * dy;
      if (cc > 0 && a > 0) {
        const double bh = ox * dx + oy * dy;
        const double disc = bh * bh - a * cc;
        if (disc >= 0 && bh < 0) {
          const double s = (-bh - std::sqrt(disc)) / a;
          const double zh = oz + s * dz;
          if (zh >= zb && zh <= zt) {
            best = s;
            side = true;
          }
        }
      }
      // Caps: top when the camera is above it, bottom when below.
      if (best == kNone && dz != 0 && capSeen) {
        const double s = (zcap - oz) / dz;
        if (s > 0) {
          const double px = ox + s * dx, py = oy + s * dy;
          if (px * px + py * py <= r2) best = s;
        }
      }
      if (best > c.znear && best < kNone) {
        const float zz = static_cast<float>(best);
        const int idx = j * c.W + i;
        if (zz < c.z[idx]) {
          if (!c.shading) {
            c.put(idx, zz, cy.rgb);
          } else if (side) {
            const Eigen::Vector3d n((ox + best * dx) / r, (oy + best * dy) / r, 0);
            c.put(idx, zz, c.shaded(cy.rgb, n));
          } else {
            c.put(idx, zz, oz > zt ? capTop : capBottom);
          }
        }
      }
    }
  }
}

void drawSphere(Ctx& c, const Sphere& sp) {
  if (!finite3(sp.center) || !std::isfinite(sp.radius) || !(sp.radius > 0)) return;
  const Eigen::Vector3d o = c.t - sp.center;
  const double r = sp.radius, cc = o.squaredNorm() - r * r;
  if (cc <= 0) return;  // camera inside the sphere: skip it
  const Eigen::Vector3d ext(r, r, r);
  int i0, i1, j0, j1;
  if (!screenBounds(c, sp.center - ext, sp.center + ext, &i0, &i1, &j0, &j1)) return;
  const Eigen::Vector3d Di = c.R.col(0) / c.fx, Dj = c.R.col(1) / c.fy;
  const Eigen::Vector3d D0 = c.R.col(2) - Di * c.cx - Dj * c.cy;
  for (int j = j0; j <= j1; ++j) {
    const Eigen::Vector3d Drow = D0 + Dj * j;
    for (int i = i0; i <= i1; ++i) {
      const Eigen::Vector3d d = Drow + Di * i;
      const double a = d.squaredNorm(), bh = o.dot(d), disc = bh * bh - a * cc;
      if (!(disc >= 0 && bh < 0)) continue;
      const double s = (-bh - std::sqrt(disc)) / a;
      if (!(s > c.znear)) continue;
      const float zz = static_cast<float>(s);
      const int idx = j * c.W + i;
      if (zz < c.z[idx]) c.put(idx, zz, c.shading ? c.shaded(sp.rgb, (o + s * d) / r) : sp.rgb);
    }
  }
}

void drawTarget(Ctx& c, const Target& tg) {
  if (!finite3(tg.center) || !std::isfinite(tg.yaw) || !std::isfinite(tg.square) ||
      !std::isfinite(tg.dot_radius) || !std::isfinite(tg.plate_margin))
    return;
  if (!(tg.square > 0)) return;
  const Eigen::Vector3d n_w(std::cos(tg.yaw), std::sin(tg.yaw), 0);
  const Eigen::Vector3d right(-std::sin(tg.yaw), std::cos(tg.yaw), 0);  // seen from the front
  const Eigen::Vector3d up(0, 0, 1);
  const double side = n_w.dot(c.t - tg.center);
  if (side == 0) return;  // edge-on
  const bool front = side > 0;
  const double h = 0.5 * tg.square;
  const double rd = std::max(0.0, tg.dot_radius);
  const double ph = h + std::max({0.0, tg.plate_margin, rd});
  Poly poly;
  poly.n = 4;
  poly.v[0] = c.toCam(tg.center - right * ph - up * ph);
  poly.v[1] = c.toCam(tg.center + right * ph - up * ph);
  poly.v[2] = c.toCam(tg.center + right * ph + up * ph);
  poly.v[3] = c.toCam(tg.center - right * ph + up * ph);
  const Eigen::Vector3d n_c = c.Rt * n_w, C_c = c.toCam(tg.center);
  const double d = n_c.dot(C_c);
  if (!(std::abs(d) > 1e-12)) return;
  const Affine inv = inverseDepth(c, n_c, d);
  // Plate coordinates of the hit: s = right_c . (z*ray - C_c), t = up_c . (z*ray - C_c).
  const Eigen::Vector3d r_c = c.Rt * right, u_c = c.Rt * up;
  const Affine sr = c.dotRay(r_c), tr = c.dotRay(u_c);
  const double s0 = r_c.dot(C_c), t0 = u_c.dot(C_c);
  const double ds[4] = {-h, h, h, -h}, dt[4] = {h, h, -h, -h};  // TL, TR, BR, BL
  const double r2 = rd * rd;
  rasterPolygon(c, poly, [&](int i, int j) {
    const double iz = inv.at(i, j);
    if (!(iz > 0)) return;
    const double z = 1.0 / iz;
    const float zz = static_cast<float>(z);
    const int idx = j * c.W + i;
    if (!(zz < c.z[idx] + kTargetTieM)) return;
    cv::Vec3b col = tg.plate_rgb;
    if (front && rd > 0) {
      const double s = z * sr.at(i, j) - s0, t = z * tr.at(i, j) - t0;
      for (int k = 0; k < 4; ++k) {
        const double es = s - ds[k], et = t - dt[k];
        if (es * es + et * et <= r2) {
          col = tg.dot_rgb[k];
          break;
        }
      }
    }
    c.put(idx, std::min(zz, c.z[idx]), col);
  });
}

bool validPose(const CameraPose& cam) {
  if (!cam.world_R_cam.allFinite() || !cam.world_t_cam.allFinite()) return false;
  const Eigen::Matrix3d e =
      cam.world_R_cam.transpose() * cam.world_R_cam - Eigen::Matrix3d::Identity();
  return e.cwiseAbs().maxCoeff() < 1e-6 && cam.world_R_cam.determinant() > 0;
}

bool validIntrinsics(const Intrinsics& K) {
  return std::isfinite(K.fx) && std::isfinite(K.fy) && std::isfinite(K.cx) && std::isfinite(K.cy) &&
         K.fx > 0 && K.fy > 0;
}

}  // namespace

CameraPose CameraPose::horizontal(const Eigen::Vector3d& centre, double yaw) {
  CameraPose p;
  const double c = std::cos(yaw), s = std::sin(yaw);
  // Columns: camera x (right), y (down), z (forward) in the world.
  p.world_R_cam << s, 0, c,  //
      -c, 0, s,              //
      0, -1, 0;
  p.world_t_cam = centre;
  return p;
}

std::array<Eigen::Vector3d, 4> Target::dotCenters() const {
  const Eigen::Vector3d right(-std::sin(yaw), std::cos(yaw), 0), up(0, 0, 1);
  const double h = 0.5 * square;
  return {center - right * h + up * h, center + right * h + up * h, center + right * h - up * h,
          center - right * h - up * h};
}

std::array<DotView, 4> targetView(const Target& tg, const CameraPose& cam, const Intrinsics& K,
                                  const Frame& frame) {
  std::array<DotView, 4> out{};
  if (!validPose(cam) || !validIntrinsics(K) || !finite3(tg.center) || !std::isfinite(tg.yaw))
    return out;
  const bool haveDepth = frame.depth_m.type() == CV_32FC1 && frame.depth_m.cols == K.width &&
                         frame.depth_m.rows == K.height;
  const Eigen::Vector3d n_w(std::cos(tg.yaw), std::sin(tg.yaw), 0);
  const Eigen::Vector3d right(-std::sin(tg.yaw), std::cos(tg.yaw), 0), up(0, 0, 1);
  const bool front = n_w.dot(cam.world_t_cam - tg.center) > 0;
  const Eigen::Matrix3d Rt = cam.world_R_cam.transpose();
  const Eigen::Vector3d n_c = Rt * n_w;
  const double d = n_c.dot(Rt * (tg.center - cam.world_t_cam));
  // Is world point p, on the plate, seen (not hidden) at its nearest pixel?
  auto seen = [&](const Eigen::Vector3d& p, Eigen::Vector2d* uvOut, bool* inImage) {
    Eigen::Vector2d uv;
    if (!project(cam, K, p, &uv)) return false;
    if (uvOut) *uvOut = uv;
    const long i = std::lround(uv.x()), j = std::lround(uv.y());
    const bool in = i >= 0 && j >= 0 && i < K.width && j < K.height;
    if (inImage) *inImage = in;
    if (!in || !haveDepth || !front) return false;
    const Eigen::Vector3d ray((i - K.cx) / K.fx, (j - K.cy) / K.fy, 1.0);
    const double den = n_c.dot(ray);
    if (den == 0) return false;
    const double zPlate = d / den;
    const float zPix = frame.depth_m.at<float>(static_cast<int>(j), static_cast<int>(i));
    return zPix > 0 && std::abs(zPix - zPlate) <= 1e-3;
  };
  const auto centres = tg.dotCenters();
  for (int k = 0; k < 4; ++k) {
    DotView& v = out[k];
    v.in_front = project(cam, K, centres[k], &v.uv, &v.depth);
    if (!v.in_front) continue;
    v.visible = seen(centres[k], nullptr, &v.in_image);
    int ok = v.visible ? 1 : 0;
    for (int m = 0; m < 16; ++m) {
      const double a = 2.0 * 3.14159265358979323846 * m / 16.0;
      const Eigen::Vector3d p =
          centres[k] + 0.9 * tg.dot_radius * (std::cos(a) * right + std::sin(a) * up);
      ok += seen(p, nullptr, nullptr) ? 1 : 0;
    }
    v.visible_fraction = ok / 17.0;
  }
  return out;
}

namespace {
bool extentOf(const CameraPose& cam, const Intrinsics& K, const Eigen::Vector3d* pts, int n,
              double* u_min, double* u_max) {
  if (!validPose(cam) || !validIntrinsics(K)) return false;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int k = 0; k < n; ++k) {
    Eigen::Vector2d uv;
    if (!project(cam, K, pts[k], &uv)) return false;
    lo = std::min(lo, uv.x());
    hi = std::max(hi, uv.x());
  }
  if (u_min) *u_min = lo;
  if (u_max) *u_max = hi;
  return true;
}
}  // namespace

bool imageColumns(const Box& b, const CameraPose& cam, const Intrinsics& K, double* u_min,
                  double* u_max) {
  if (!finite3(b.center) || !finite3(b.size) || !std::isfinite(b.yaw)) return false;
  if (!(b.size.x() > 0 && b.size.y() > 0 && b.size.z() > 0)) return false;
  const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d h = 0.5 * b.size;
  const Eigen::Vector3d local = Rb.transpose() * (cam.world_t_cam - b.center);
  if ((local.cwiseAbs().array() <= h.array()).all()) return false;  // camera inside
  Eigen::Vector3d pts[8];
  for (int q = 0; q < 8; ++q)
    pts[q] = b.center + Rb * Eigen::Vector3d((q & 1) ? h.x() : -h.x(), (q & 2) ? h.y() : -h.y(),
                                             (q & 4) ? h.z() : -h.z());
  return extentOf(cam, K, pts, 8, u_min, u_max);
}

bool imageColumns(const Cylinder& cy, const CameraPose& cam, const Intrinsics& K, double* u_min,
                  double* u_max) {
  if (!finite3(cy.base) || !std::isfinite(cy.radius) || !std::isfinite(cy.height)) return false;
  if (!(cy.radius > 0 && cy.height > 0)) return false;
  // Tangent points of the circle seen from the camera's floor position.
  const Eigen::Vector2d o = cam.world_t_cam.head<2>() - cy.base.head<2>();
  const double dist = o.norm(), r = cy.radius;
  if (!(dist > r)) return false;  // camera inside (or above/below) the disc
  const double phi = std::atan2(o.y(), o.x()), beta = std::acos(r / dist);
  Eigen::Vector3d pts[4];
  for (int k = 0; k < 2; ++k) {
    const double a = phi + (k ? beta : -beta);
    const Eigen::Vector2d p = cy.base.head<2>() + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    pts[2 * k] = Eigen::Vector3d(p.x(), p.y(), cy.base.z());
    pts[2 * k + 1] = Eigen::Vector3d(p.x(), p.y(), cy.base.z() + cy.height);
  }
  return extentOf(cam, K, pts, 4, u_min, u_max);
}

bool project(const CameraPose& cam, const Intrinsics& K, const Eigen::Vector3d& world,
             Eigen::Vector2d* uv, double* depth) {
  const Eigen::Vector3d X = cam.world_R_cam.transpose() * (world - cam.world_t_cam);
  if (!X.allFinite() || !(X.z() > 0)) return false;
  if (uv) *uv = Eigen::Vector2d(K.fx * X.x() / X.z() + K.cx, K.fy * X.y() / X.z() + K.cy);
  if (depth) *depth = X.z();
  return true;
}

void render(const Scene& scene, const CameraPose& cam, const Intrinsics& K, Frame* out) {
  if (!out) return;
  if (K.width <= 0 || K.height <= 0 || K.width > kMaxImageSide || K.height > kMaxImageSide) {
    out->rgb.release();
    out->depth_mm.release();
    out->depth_m.release();
    return;
  }
  // The renderer indexes the buffers linearly: a caller's non-continuous view (ROI) of the
  // right size is replaced, not written through.
  for (cv::Mat* m : {&out->rgb, &out->depth_mm, &out->depth_m})
    if (!m->isContinuous()) m->release();
  out->rgb.create(K.height, K.width, CV_8UC3);
  out->depth_mm.create(K.height, K.width, CV_16UC1);
  out->depth_m.create(K.height, K.width, CV_32FC1);
  if (!validPose(cam) || !validIntrinsics(K)) {  // black frame, no depth
    out->rgb.setTo(cv::Scalar::all(0));
    out->depth_mm.setTo(cv::Scalar::all(0));
    out->depth_m.setTo(cv::Scalar::all(0));
    return;
  }

  Ctx c;
  c.W = K.width;
  c.H = K.height;
  c.fx = K.fx;
  c.fy = K.fy;
  c.cx = K.cx;
  c.cy = K.cy;
  c.R = cam.world_R_cam;
  c.Rt = cam.world_R_cam.transpose();
  c.t = cam.world_t_cam;
  c.znear = std::isfinite(scene.near_clip) && scene.near_clip > 1e-6 ? scene.near_clip : 0.01;
  c.z = out->depth_m.ptr<float>();
  c.rgb = &out->rgb;
  c.shading = scene.shading;
  if (!scene.cylinders.empty()) {
    c.colS.resize(c.W);
    c.colC.resize(c.W);
  }

  drawBackgroundAndFloor(c, scene.floor, scene.floor_rgb, scene.background_rgb);
  for (const Box& b : scene.boxes) drawBox(c, b);
  for (const Cylinder& cy : scene.cylinders) drawCylinder(c, cy);
  for (const Sphere& sp : scene.spheres) drawSphere(c, sp);
  for (const Target& tg : scene.targets) drawTarget(c, tg);

  // Depth images: z-buffer +inf -> 0; millimetres rounded, 0 beyond max_depth.
  const double maxd = std::isfinite(scene.max_depth) ? scene.max_depth : 0.0;
  // m = z*1000 + 0.5 is kept when floor(m) <= max_depth in mm (and fits 16 bits).
  const double maxmm = std::floor(std::min(maxd * 1000.0, 65535.0)) + 1.0;
  const int n = c.W * c.H;
  float* zf = c.z;
  uint16_t* mm = out->depth_mm.ptr<uint16_t>();
  for (int k = 0; k < n; ++k) {
    // z > 0 always (near clip); +inf fails the range test. Rounding of a positive value.
    const float zz = zf[k];
    const double m = static_cast<double>(zz) * 1000.0 + 0.5;
    const bool ok = m < maxmm;
    mm[k] = ok ? static_cast<uint16_t>(m) : 0;
    zf[k] = zz == std::numeric_limits<float>::infinity() ? 0.f : zz;
  }
}

}  // namespace ms::render
