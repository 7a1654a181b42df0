// Unit tests of the CPU renderer (sim/render): target dot centroids against the analytic
// pinhole projection, depth against analytic ray casts, occlusion, fill rule, clipping and
// degenerate inputs. Reference values are computed here independently of the renderer.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <set>

#include "render.h"

using namespace ms::render;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) {
  return d * kPi / 180.0;
}

struct Blob {
  int count = 0;
  Vector2d centroid{0, 0};
  int umin = 1 << 30, umax = -1, vmin = 1 << 30, vmax = -1;
};

Blob blobOf(const Frame& f, const cv::Vec3b& rgb) {
  Blob b;
  double su = 0, sv = 0;
  for (int v = 0; v < f.rgb.rows; ++v)
    for (int u = 0; u < f.rgb.cols; ++u)
      if (f.rgb.at<cv::Vec3b>(v, u) == rgb) {
        ++b.count;
        su += u;
        sv += v;
        b.umin = std::min(b.umin, u);
        b.umax = std::max(b.umax, u);
        b.vmin = std::min(b.vmin, v);
        b.vmax = std::max(b.vmax, v);
      }
  if (b.count) b.centroid = Vector2d(su / b.count, sv / b.count);
  return b;
}

Eigen::Matrix3d kMat(const Intrinsics& K) {
  Eigen::Matrix3d k;
  k << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1;
  return k;
}

// Centre of the image ellipse of a disc (centre c, in-plane unit axes e1, e2, radius r):
// the image conic is H^-T Q H^-1 with H = K [e1 e2 c] (camera frame) and Q the circle.
// Also returns the ellipse area in px^2.
Vector2d ellipseCentre(const CameraPose& cam, const Intrinsics& K, const Vector3d& c,
                       const Vector3d& e1, const Vector3d& e2, double r, double* area) {
  const Eigen::Matrix3d Rt = cam.world_R_cam.transpose();
  Eigen::Matrix3d M;
  M.col(0) = Rt * e1;
  M.col(1) = Rt * e2;
  M.col(2) = Rt * (c - cam.world_t_cam);
  const Eigen::Matrix3d H = kMat(K) * M;
  const Eigen::Matrix3d Q = Eigen::Vector3d(1, 1, -r * r).asDiagonal();
  const Eigen::Matrix3d Hi = H.inverse();
  Eigen::Matrix3d C = Hi.transpose() * Q * Hi;
  C /= -C(2, 2) > 0 ? -1 : 1;
  const Eigen::Matrix2d A = C.topLeftCorner<2, 2>();
  const Vector2d b = C.topRightCorner<2, 1>();
  const Vector2d x0 = -A.inverse() * b;
  if (area) {
    // (x - x0)^T A (x - x0) = x0^T A x0 - c  => area = pi * k / sqrt(det A)
    const double k = x0.dot(A * x0) - C(2, 2);
    *area = kPi * k / std::sqrt(A.determinant());
  }
  return x0;
}

// World direction (not normalized; camera-frame z = 1) of the ray through pixel (u, v).
Vector3d rayDir(const CameraPose& cam, const Intrinsics& K, double u, double v) {
  return cam.world_R_cam * Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
}

Scene emptyScene() {
  Scene s;
  s.floor = false;
  return s;
}

// Camera at `pos` looking horizontally at `look` (heading only).
CameraPose lookAt(const Vector3d& pos, const Vector3d& look) {
  return CameraPose::horizontal(pos, std::atan2(look.y() - pos.y(), look.x() - pos.x()));
}

}  // namespace

TEST(RenderProject, HorizontalPoseAxes) {
  Intrinsics K;
  const double yaw = deg(30);
  const CameraPose cam = CameraPose::horizontal(Vector3d(1, 2, 0.5), yaw);
  const Vector3d fwd(std::cos(yaw), std::sin(yaw), 0), left(-std::sin(yaw), std::cos(yaw), 0);
  Vector2d uv;
  double z = 0;
  ASSERT_TRUE(project(cam, K, cam.world_t_cam + 2.0 * fwd, &uv, &z));
  EXPECT_NEAR(uv.x(), K.cx, 1e-9);
  EXPECT_NEAR(uv.y(), K.cy, 1e-9);
  EXPECT_NEAR(z, 2.0, 1e-12);
  // 0.1 m to the right at 2 m: u = cx + fx * 0.05; 0.1 m up: v = cy - fy * 0.05.
  ASSERT_TRUE(project(cam, K, cam.world_t_cam + 2.0 * fwd - 0.1 * left, &uv));
  EXPECT_NEAR(uv.x(), K.cx + 25.0, 1e-9);
  ASSERT_TRUE(project(cam, K, cam.world_t_cam + 2.0 * fwd + Vector3d(0, 0, 0.1), &uv));
  EXPECT_NEAR(uv.y(), K.cy - 25.0, 1e-9);
  EXPECT_FALSE(project(cam, K, cam.world_t_cam - 1.0 * fwd, &uv));
  EXPECT_FALSE(project(cam, K, cam.world_t_cam, &uv));
  // Rotation is orthonormal and right handed.
  EXPECT_NEAR((cam.world_R_cam.transpose() * cam.world_R_cam - Eigen::Matrix3d::Identity()).norm(),
              0, 1e-12);
  EXPECT_NEAR(cam.world_R_cam.determinant(), 1.0, 1e-12);
}

TEST(RenderTarget, DotOrderSeenFromFront) {
  Target t;
  t.center = Vector3d(0, 0, 0.5);
  t.yaw = deg(180);  // front faces -x
  const auto d = t.dotCenters();
  const CameraPose cam = CameraPose::horizontal(Vector3d(-2, 0, 0.5), 0);  // looks along +x
  Intrinsics K;
  Vector2d p[4];
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(project(cam, K, d[k], &p[k]));
  EXPECT_LT(p[0].x(), p[1].x());  // TL left of TR
  EXPECT_LT(p[0].y(), p[3].y());  // TL above BL
  EXPECT_GT(p[2].x(), p[3].x());  // BR right of BL
  EXPECT_GT(p[2].y(), p[1].y());  // BR below TR
  EXPECT_NEAR((d[1] - d[0]).norm(), t.square, 1e-12);
}

// The requirement: dot pixel centroids within 0.5 px of the analytic projection of the dot
// centres, at several distances, plate rotations up to +-60 deg, off-axis positions.
TEST(RenderTarget, DotCentroidsMatchProjection) {
  Intrinsics K;
  Target tg;
  tg.center = Vector3d(0, 0, 0.45);
  int checked = 0;
  double worst = 0, worstConic = 0;
  for (double dist : {1.0, 1.7, 2.5, 4.0, 6.0}) {
    for (double rot : {-60.0, -35.0, 0.0, 20.0, 45.0, 60.0}) {
      for (int off = 0; off < 2; ++off) {
        // Camera on the circle around the target at bearing `rot` from its normal, aimed
        // with an off-axis yaw offset and a height offset.
        tg.yaw = deg(10);
        const double bearing = tg.yaw + deg(rot);
        const Vector3d pos = tg.center + dist * Vector3d(std::cos(bearing), std::sin(bearing), 0) +
                             Vector3d(0, 0, off ? 0.13 : -0.05);
        CameraPose cam = lookAt(pos, tg.center);
        if (off)
          cam = CameraPose::horizontal(
              pos, std::atan2(-pos.y() + tg.center.y(), -pos.x() + tg.center.x()) +
                       deg(12) * (0.3 / dist + 0.2));
        Scene s;  // with floor
        s.targets.push_back(tg);
        Frame f;
        render(s, cam, K, &f);
        const auto centres = tg.dotCenters();
        const Vector3d right(-std::sin(tg.yaw), std::cos(tg.yaw), 0), up(0, 0, 1);
        for (int k = 0; k < 4; ++k) {
          Vector2d uv;
          ASSERT_TRUE(project(cam, K, centres[k], &uv));
          ASSERT_TRUE(uv.x() > 5 && uv.x() < K.width - 5 && uv.y() > 5 && uv.y() < K.height - 5);
          const Blob b = blobOf(f, tg.dot_rgb[k]);
          ASSERT_GT(b.count, 0) << "dist " << dist << " rot " << rot << " dot " << k;
          const double err = (b.centroid - uv).norm();
          double area = 0;
          const Vector2d ec = ellipseCentre(cam, K, centres[k], right, up, tg.dot_radius, &area);
          const double errConic = (b.centroid - ec).norm();
          EXPECT_LT(err, 0.5) << "dist " << dist << " rot " << rot << " off " << off << " dot " << k
                              << " centroid " << b.centroid.transpose() << " proj "
                              << uv.transpose();
          // Against the exact centre of the image ellipse the residual is the sampling error
          // of binary coverage at pixel centres, which grows as the dot shrinks (0.36 px at a
          // 2.2 px radius); the pixel count matches the ellipse area.
          const double rho = std::sqrt(area / kPi);  // equivalent image radius, px
          EXPECT_LT(errConic, rho >= 5 ? 0.2 : 0.4)
              << "dist " << dist << " rot " << rot << " dot " << k;
          EXPECT_NEAR(b.count, area, 0.15 * area + 4) << "dist " << dist << " rot " << rot;
          worst = std::max(worst, err);
          worstConic = std::max(worstConic, errConic);
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 5 * 6 * 2 * 4);
  RecordProperty("worst_centroid_error_px", std::to_string(worst));
  RecordProperty("worst_centroid_vs_ellipse_centre_px", std::to_string(worstConic));
}

// Under perspective the centroid of a projected disc is the ellipse centre, not the
// projection of the disc centre. Close up and tilted the two separate; the renderer follows
// the true geometry (the ellipse centre), which is why dots must stay small relative to
// their distance (README: bias ~ f r^2 sin(2a) / (2 Z^2)).
TEST(RenderTarget, CloseTiltedDotFollowsEllipseCentre) {
  Intrinsics K;
  Target tg;
  tg.center = Vector3d(0, 0, 0.5);
  tg.yaw = 0;
  tg.dot_radius = 0.06;
  tg.square = 0.3;
  tg.plate_margin = 0.08;
  const double bearing = deg(55), dist = 0.7;
  const Vector3d pos = tg.center + dist * Vector3d(std::cos(bearing), std::sin(bearing), 0);
  const CameraPose cam = lookAt(pos, tg.center);
  Scene s = emptyScene();
  s.targets.push_back(tg);
  Frame f;
  render(s, cam, K, &f);
  const Vector3d right(-std::sin(tg.yaw), std::cos(tg.yaw), 0), up(0, 0, 1);
  const auto centres = tg.dotCenters();
  double maxBias = 0;
  for (int k = 0; k < 4; ++k) {
    Vector2d uv;
    ASSERT_TRUE(project(cam, K, centres[k], &uv));
    const Vector2d ec = ellipseCentre(cam, K, centres[k], right, up, tg.dot_radius, nullptr);
    const Blob b = blobOf(f, tg.dot_rgb[k]);
    ASSERT_GT(b.count, 100);
    maxBias = std::max(maxBias, (ec - uv).norm());
    EXPECT_LT((b.centroid - ec).norm(), 0.1) << "dot " << k;
  }
  EXPECT_GT(maxBias, 1.0);  // the effect is real at this size and distance
}

TEST(RenderTarget, BackSideShowsPlateWithoutDots) {
  Intrinsics K;
  Target tg;
  tg.center = Vector3d(0, 0, 0.5);
  tg.yaw = 0;                                                              // front faces +x
  const CameraPose cam = CameraPose::horizontal(Vector3d(-2, 0, 0.5), 0);  // behind it
  Scene s = emptyScene();
  s.targets.push_back(tg);
  Frame f;
  render(s, cam, K, &f);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(blobOf(f, tg.dot_rgb[k]).count, 0);
  EXPECT_GT(blobOf(f, tg.plate_rgb).count, 1000);
}

TEST(RenderTarget, FlushOnWallIsVisible) {
  Intrinsics K;
  Box wall;
  wall.center = Vector3d(3.05, 0, 1);
  wall.size = Vector3d(0.1, 4, 2);
  Target tg;
  tg.center = Vector3d(3.0, 0, 0.6);  // exactly on the wall's front face
  tg.yaw = kPi;
  Scene s;
  s.boxes.push_back(wall);
  s.targets.push_back(tg);
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0.3, 0.6), deg(-3));
  Frame f;
  render(s, cam, K, &f);
  for (int k = 0; k < 4; ++k) EXPECT_GT(blobOf(f, tg.dot_rgb[k]).count, 10) << k;
}

// Depth of a box face seen obliquely against an independent ray/plane computation.
TEST(RenderDepth, WallMatchesAnalyticWithin1mm) {
  Intrinsics K;
  Box wall;
  wall.center = Vector3d(4, 1, 1);
  wall.size = Vector3d(0.2, 5, 2);
  wall.yaw = deg(25);
  Scene s;
  s.boxes.push_back(wall);
  s.max_depth = 20;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.7), deg(8));
  Frame f;
  render(s, cam, K, &f);
  // Front face: normal -x of the box frame.
  const Vector3d n(-std::cos(wall.yaw), -std::sin(wall.yaw), 0);
  const Vector3d p0 = wall.center + n * 0.1;
  const Vector3d e1(-std::sin(wall.yaw), std::cos(wall.yaw), 0);
  int tested = 0;
  for (int v = 10; v < K.height; v += 23) {
    for (int u = 7; u < K.width; u += 29) {
      const Vector3d d = rayDir(cam, K, u, v);
      const double s_ = n.dot(p0 - cam.world_t_cam) / n.dot(d);  // = camera z (d has z_c = 1)
      const Vector3d hit = cam.world_t_cam + s_ * d;
      const double a = e1.dot(hit - p0), h = hit.z();
      if (!(s_ > 0) || std::abs(a) > 2.45 || h < 0.05 || h > 1.95) continue;  // off the face
      const double mm = f.depth_mm.at<uint16_t>(v, u);
      EXPECT_NEAR(mm, s_ * 1000.0, 1.0) << "pixel " << u << "," << v;
      EXPECT_NEAR(f.depth_m.at<float>(v, u), s_, 1e-5);
      EXPECT_EQ(f.rgb.at<cv::Vec3b>(v, u), wall.rgb);
      ++tested;
    }
  }
  EXPECT_GT(tested, 100);
}

// Analytic ray/vertical-cylinder depth (side surface), written in 2-D here.
TEST(RenderDepth, CylinderMatchesAnalyticWithin1mm) {
  Intrinsics K;
  Cylinder cy;
  cy.base = Vector3d(2.5, -0.4, 0);
  cy.radius = 0.35;
  cy.height = 1.2;
  cy.rgb = cv::Vec3b(200, 50, 10);
  Scene s;
  s.cylinders.push_back(cy);
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.6), deg(-5));
  Frame f;
  render(s, cam, K, &f);
  int tested = 0;
  for (int v = 3; v < K.height; v += 11) {
    for (int u = 0; u < K.width; u += 3) {
      const Vector3d d = rayDir(cam, K, u, v);
      const Vector2d o = cam.world_t_cam.head<2>() - cy.base.head<2>(), dd = d.head<2>();
      // |o + s dd|^2 = r^2
      const double A = dd.squaredNorm(), B = o.dot(dd), C = o.squaredNorm() - cy.radius * cy.radius;
      const double disc = B * B - A * C;
      if (disc < 0) continue;
      const double sHit = (-B - std::sqrt(disc)) / A;
      const double z = cam.world_t_cam.z() + sHit * d.z();
      // away from silhouette (grazing) and rims
      if (disc < 1e-3 * B * B || z < 0.02 || z > 1.18) continue;
      EXPECT_NEAR(f.depth_mm.at<uint16_t>(v, u), sHit * 1000.0, 1.0) << u << "," << v;
      EXPECT_EQ(f.rgb.at<cv::Vec3b>(v, u), cy.rgb);
      ++tested;
    }
  }
  EXPECT_GT(tested, 100);
  // Silhouette: at the camera's row, the cylinder's pixels span exactly the columns whose
  // rays pass within r of the axis.
  const int v = static_cast<int>(K.cy);
  int expectedMin = -1, expectedMax = -1, gotMin = -1, gotMax = -1;
  for (int u = 0; u < K.width; ++u) {
    const Vector3d d = rayDir(cam, K, u, v);
    const Vector2d o = cam.world_t_cam.head<2>() - cy.base.head<2>(), dd = d.head<2>();
    const double B = o.dot(dd), disc = B * B - dd.squaredNorm() * (o.squaredNorm() - 0.35 * 0.35);
    if (disc >= 0) {
      if (expectedMin < 0) expectedMin = u;
      expectedMax = u;
    }
    if (f.rgb.at<cv::Vec3b>(v, u) == cy.rgb) {
      if (gotMin < 0) gotMin = u;
      gotMax = u;
    }
  }
  EXPECT_EQ(gotMin, expectedMin);
  EXPECT_EQ(gotMax, expectedMax);
}

TEST(RenderDepth, CylinderTopCapFromAbove) {
  Intrinsics K;
  Cylinder cy;
  cy.base = Vector3d(1.5, 0, 0);
  cy.radius = 0.3;
  cy.height = 0.4;
  Scene s = emptyScene();
  s.cylinders.push_back(cy);
  CameraPose cam;
  // Looking 40 deg down.
  const double pitch = deg(40);
  cam = CameraPose::horizontal(Vector3d(0, 0, 1.5), 0);
  cam.world_R_cam =
      Eigen::AngleAxisd(pitch, Vector3d::UnitY()).toRotationMatrix() * cam.world_R_cam;
  Frame f;
  render(s, cam, K, &f);
  int tested = 0;
  for (int v = 0; v < K.height; v += 5)
    for (int u = 0; u < K.width; u += 5) {
      const Vector3d d = rayDir(cam, K, u, v);
      const double sc = (0.4 - 1.5) / d.z();
      const Vector3d p = cam.world_t_cam + sc * d;
      if (sc > 0 && (p.head<2>() - cy.base.head<2>()).norm() < 0.29) {
        EXPECT_NEAR(f.depth_mm.at<uint16_t>(v, u), sc * 1000.0, 1.0);
        ++tested;
      }
    }
  EXPECT_GT(tested, 50);
}

TEST(RenderDepth, FloorMatchesAnalyticWithin1mm) {
  Intrinsics K;
  K.width = 320;
  K.height = 240;
  K.fx = K.fy = 260;
  K.cx = 159.5;
  K.cy = 119.5;
  Scene s;
  s.max_depth = 20;
  CameraPose cam = CameraPose::horizontal(Vector3d(0.3, -0.2, 0.8), deg(70));
  // Tilt it a little down and roll it, so floor depth varies along rows as well.
  cam.world_R_cam = cam.world_R_cam *
                    Eigen::AngleAxisd(deg(12), Vector3d::UnitX()).toRotationMatrix() *
                    Eigen::AngleAxisd(deg(5), Vector3d::UnitZ()).toRotationMatrix();
  Frame f;
  render(s, cam, K, &f);
  int tested = 0, far = 0;
  for (int v = 0; v < K.height; v += 3)
    for (int u = 0; u < K.width; u += 3) {
      const Vector3d d = rayDir(cam, K, u, v);
      if (d.z() >= 0) {
        EXPECT_EQ(f.depth_mm.at<uint16_t>(v, u), 0);  // at or above the horizon
        EXPECT_EQ(f.rgb.at<cv::Vec3b>(v, u), s.background_rgb);
        continue;
      }
      const double z = -cam.world_t_cam.z() / d.z();
      if (z > 20.0) {
        EXPECT_EQ(f.depth_mm.at<uint16_t>(v, u), 0);
        EXPECT_EQ(f.rgb.at<cv::Vec3b>(v, u), s.floor_rgb);  // colour has no range limit
        ++far;
        continue;
      }
      EXPECT_NEAR(f.depth_mm.at<uint16_t>(v, u), z * 1000.0, 1.0) << u << "," << v;
      ++tested;
    }
  EXPECT_GT(tested, 1000);
  EXPECT_GT(far, 10);
}

TEST(RenderOcclusion, BoxHidesDotsBehindIt) {
  Intrinsics K;
  Target tg;
  tg.center = Vector3d(3, 0, 0.5);
  tg.yaw = kPi;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0);
  // A post at 1.5 m covering the left half of the target as seen from the camera
  // (left = +y); its right edge at y = 0 projects to the image centre.
  Box post;
  post.center = Vector3d(1.5, 0.25, 0.5);
  post.size = Vector3d(0.1, 0.5, 1.0);
  post.rgb = cv::Vec3b(10, 20, 30);
  Scene s;
  s.targets.push_back(tg);
  s.boxes.push_back(post);
  Frame f;
  render(s, cam, K, &f);
  EXPECT_EQ(blobOf(f, tg.dot_rgb[0]).count, 0);  // TL hidden
  EXPECT_EQ(blobOf(f, tg.dot_rgb[3]).count, 0);  // BL hidden
  const auto centres = tg.dotCenters();
  for (int k : {1, 2}) {
    Vector2d uv;
    ASSERT_TRUE(project(cam, K, centres[k], &uv));
    const Blob b = blobOf(f, tg.dot_rgb[k]);
    ASSERT_GT(b.count, 20);
    EXPECT_LT((b.centroid - uv).norm(), 0.5);
  }
  // Where the post is, the depth is the post's front face (1.45 m).
  Vector2d uvPost;
  ASSERT_TRUE(project(cam, K, Vector3d(1.45, 0.2, 0.5), &uvPost));
  EXPECT_EQ(f.depth_mm.at<uint16_t>(static_cast<int>(uvPost.y()), static_cast<int>(uvPost.x())),
            1450);
  // Ground-truth visibility agrees.
  auto view = targetView(tg, cam, K, f);
  EXPECT_FALSE(view[0].visible);
  EXPECT_FALSE(view[3].visible);
  EXPECT_EQ(view[0].visible_fraction, 0.0);
  EXPECT_TRUE(view[1].visible);
  EXPECT_TRUE(view[2].visible);
  EXPECT_EQ(view[1].visible_fraction, 1.0);
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(view[k].in_image);
  // Without the post, the left dots are there.
  s.boxes.clear();
  render(s, cam, K, &f);
  EXPECT_GT(blobOf(f, tg.dot_rgb[0]).count, 20);
  EXPECT_GT(blobOf(f, tg.dot_rgb[3]).count, 20);
  view = targetView(tg, cam, K, f);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(view[k].visible_fraction, 1.0) << k;
  // A thin post in front of one dot's edge: partly visible.
  Cylinder pole;
  pole.base = Vector3d(1.5, centres[1].y() * 0.5 - 0.0102 * 0.5, 0);
  pole.radius = 0.004;
  pole.height = 2;
  s.cylinders = {pole};
  render(s, cam, K, &f);
  view = targetView(tg, cam, K, f);
  EXPECT_GT(view[1].visible_fraction, 0.0);
  EXPECT_LT(view[1].visible_fraction, 1.0);
  // From behind the plate nothing is visible; behind the camera nothing is in front.
  view = targetView(tg, CameraPose::horizontal(Vector3d(6, 0, 0.5), kPi), K, f);
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(view[k].visible);
  view = targetView(tg, CameraPose::horizontal(Vector3d(0, 0, 0.5), kPi), K, f);
  for (int k = 0; k < 4; ++k) EXPECT_FALSE(view[k].in_front);
}

TEST(RenderOcclusion, NearestWinsWhateverTheOrder) {
  Intrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 150;
  K.cx = 79.5;
  K.cy = 59.5;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0);
  Box nearBox, farBox;
  nearBox.center = Vector3d(2, 0.1, 0.5);
  nearBox.size = Vector3d(0.3, 0.3, 0.3);
  nearBox.rgb = cv::Vec3b(255, 0, 255);
  farBox.center = Vector3d(3, 0, 0.5);
  farBox.size = Vector3d(0.5, 1.0, 1.0);
  farBox.rgb = cv::Vec3b(0, 255, 255);
  Cylinder midCyl;
  midCyl.base = Vector3d(2.5, -0.1, 0);
  midCyl.radius = 0.15;
  midCyl.height = 0.8;
  midCyl.rgb = cv::Vec3b(1, 2, 3);
  Scene a;
  a.boxes = {nearBox, farBox};
  a.cylinders = {midCyl};
  Scene b = a;
  b.boxes = {farBox, nearBox};
  Frame fa, fb;
  render(a, cam, K, &fa);
  render(b, cam, K, &fb);
  EXPECT_EQ(cv::norm(fa.rgb, fb.rgb, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(fa.depth_mm, fb.depth_mm, cv::NORM_INF), 0);
  // Centre pixel: the near box; each surface's depth is consistent with its colour.
  const cv::Vec3b centre = fa.rgb.at<cv::Vec3b>(59, 79);
  EXPECT_EQ(centre, nearBox.rgb);
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const cv::Vec3b c = fa.rgb.at<cv::Vec3b>(v, u);
      const int mm = fa.depth_mm.at<uint16_t>(v, u);
      if (c == nearBox.rgb) {
        EXPECT_NEAR(mm, 1850, 1);
      }
      if (c == farBox.rgb) {
        EXPECT_NEAR(mm, 2750, 1);
      }
      if (c == midCyl.rgb) {
        EXPECT_GE(mm, 2350 - 1);
        EXPECT_LE(mm, 2650);
      }
    }
  EXPECT_GT(blobOf(fa, midCyl.rgb).count, 30);
}

// Edges falling exactly on pixel centres: the top-left rule gives each pixel to exactly one
// of two faces sharing an edge, the left and top edges included, right and bottom excluded.
TEST(RenderRaster, TopLeftRuleExactCoverage) {
  Intrinsics K;
  K.cx = 320;
  K.cy = 240;  // integer principal point: the edges below project onto pixel centres
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 1.0), 0);
  // Two boxes side by side, front faces at x = 2: y in [0, 0.2] (left, u in [270, 320))
  // and y in [-0.2, 0] (right, u in [320, 370)); z in [0.8, 1.2] -> v in [190, 290).
  Box left, right;
  left.center = Vector3d(2.5, 0.1, 1.0);
  left.size = Vector3d(1.0, 0.2, 0.4);
  left.rgb = cv::Vec3b(250, 0, 0);
  right.center = Vector3d(2.5, -0.1, 1.0);
  right.size = Vector3d(1.0, 0.2, 0.4);
  right.rgb = cv::Vec3b(0, 250, 0);
  Scene s = emptyScene();
  s.boxes = {left, right};
  Frame f;
  render(s, cam, K, &f);
  const Blob bl = blobOf(f, left.rgb), br = blobOf(f, right.rgb);
  EXPECT_EQ(bl.count, 50 * 100);
  EXPECT_EQ(br.count, 50 * 100);
  EXPECT_EQ(bl.umin, 270);
  EXPECT_EQ(bl.umax, 319);
  EXPECT_EQ(br.umin, 320);
  EXPECT_EQ(br.umax, 369);
  EXPECT_EQ(bl.vmin, 190);
  EXPECT_EQ(bl.vmax, 289);
  // The face's two triangles leave no hole along their diagonal.
  for (int v = 190; v < 290; ++v)
    for (int u = 270; u < 370; ++u) ASSERT_NE(f.rgb.at<cv::Vec3b>(v, u), s.background_rgb);
}

TEST(RenderRaster, ImageSizeAndIntrinsicsRespected) {
  for (auto [w, h, fx, fy, cx, cy] : {std::tuple{320, 240, 250.0, 250.0, 159.5, 119.5},
                                      std::tuple{1280, 960, 1000.0, 1000.0, 639.5, 479.5},
                                      std::tuple{401, 203, 300.0, 420.0, 180.2, 110.7}}) {
    Intrinsics K;
    K.width = w;
    K.height = h;
    K.fx = fx;
    K.fy = fy;
    K.cx = cx;
    K.cy = cy;
    Target tg;
    tg.center = Vector3d(2.2, 0.15, 0.6);
    tg.yaw = kPi + deg(20);
    const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.55), deg(2));
    Scene s;
    s.targets.push_back(tg);
    Frame f;
    render(s, cam, K, &f);
    ASSERT_EQ(f.rgb.cols, w);
    ASSERT_EQ(f.rgb.rows, h);
    ASSERT_EQ(f.rgb.type(), CV_8UC3);
    ASSERT_EQ(f.depth_mm.cols, w);
    ASSERT_EQ(f.depth_mm.rows, h);
    ASSERT_EQ(f.depth_mm.type(), CV_16UC1);
    const auto c = tg.dotCenters();
    for (int k = 0; k < 4; ++k) {
      Vector2d uv;
      ASSERT_TRUE(project(cam, K, c[k], &uv));
      const Blob b = blobOf(f, tg.dot_rgb[k]);
      ASSERT_GT(b.count, 3);
      EXPECT_LT((b.centroid - uv).norm(), 0.5) << w << "x" << h << " dot " << k;
    }
  }
}

TEST(RenderRaster, NothingBehindTheCamera) {
  Intrinsics K;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0);
  Scene s = emptyScene();
  Box b;
  b.center = Vector3d(-2, 0, 0.5);
  b.size = Vector3d(0.5, 0.5, 0.5);
  Cylinder cy;
  cy.base = Vector3d(-1, 0.2, 0);
  Target tg;
  tg.center = Vector3d(-3, 0, 0.5);
  tg.yaw = 0;  // facing the camera's back
  s.boxes.push_back(b);
  s.cylinders.push_back(cy);
  s.targets.push_back(tg);
  Frame f;
  render(s, cam, K, &f);
  EXPECT_EQ(cv::countNonZero(f.depth_mm), 0);
  EXPECT_EQ(blobOf(f, s.background_rgb).count, K.width * K.height);

  // A long box reaching from behind the camera to 3 m in front, beside it: only the part
  // in front is drawn, and every drawn depth is in front of the near plane.
  Box longBox;
  longBox.center = Vector3d(0.5, 0.6, 0.5);
  longBox.size = Vector3d(5.0, 0.2, 1.0);
  longBox.rgb = cv::Vec3b(9, 9, 9);
  Cylinder beside;  // a cylinder straddling the image plane
  beside.base = Vector3d(0, -0.6, 0);
  beside.radius = 0.58;
  beside.height = 1.0;
  beside.rgb = cv::Vec3b(8, 8, 8);
  s.boxes = {longBox};
  s.cylinders = {beside};
  render(s, cam, K, &f);
  EXPECT_GT(blobOf(f, longBox.rgb).count, 1000);
  EXPECT_GT(blobOf(f, beside.rgb).count, 100);
  double minZ = 0, maxZ = 0;
  cv::Mat drawn = f.depth_m > 0;
  cv::minMaxLoc(f.depth_m, &minZ, &maxZ, nullptr, nullptr, drawn);
  EXPECT_GE(minZ, s.near_clip * 0.999);
  EXPECT_LE(maxZ, 3.0 + 1e-4);
}

TEST(RenderDegenerate, DoesNotCrash) {
  Intrinsics K;
  K.width = 160;
  K.height = 120;
  K.fx = K.fy = 150;
  K.cx = 79.5;
  K.cy = 59.5;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.5), 0);
  Frame f;
  // Zero-size and NaN primitives are skipped; the rest is drawn.
  {
    Scene s;
    Box zero;
    zero.center = Vector3d(2, 0, 0.5);
    zero.size = Vector3d(0, 1, 1);
    zero.rgb = cv::Vec3b(1, 1, 1);
    Box nan;
    nan.center = Vector3d(std::nan(""), 0, 0.5);
    nan.size = Vector3d(1, 1, 1);
    Cylinder badCyl;
    badCyl.base = Vector3d(2, 0, 0);
    badCyl.radius = -1;
    Cylinder nanCyl;
    nanCyl.base = Vector3d(2, 0, 0);
    nanCyl.height = std::numeric_limits<double>::infinity();
    Target badT;
    badT.center = Vector3d(2, 0, 0.5);
    badT.yaw = std::nan("");
    Target zeroT;
    zeroT.center = Vector3d(2, 0, 0.5);
    zeroT.yaw = kPi;
    zeroT.square = 0;
    s.boxes = {zero, nan};
    s.cylinders = {badCyl, nanCyl};
    s.targets = {badT, zeroT};
    render(s, cam, K, &f);
    Frame ref;
    render(Scene{}, cam, K, &ref);  // floor only
    EXPECT_EQ(cv::norm(f.rgb, ref.rgb, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(f.depth_mm, ref.depth_mm, cv::NORM_INF), 0);
  }
  // Camera inside a box and inside a cylinder: those are skipped, no crash.
  {
    Scene s;
    Box around;
    around.center = Vector3d(0, 0, 0.5);
    around.size = Vector3d(1, 1, 1);
    around.rgb = cv::Vec3b(3, 3, 3);
    Cylinder aroundC;
    aroundC.base = Vector3d(0.1, 0, 0);
    aroundC.radius = 0.5;
    aroundC.height = 2;
    aroundC.rgb = cv::Vec3b(4, 4, 4);
    s.boxes = {around};
    s.cylinders = {aroundC};
    render(s, cam, K, &f);
    EXPECT_EQ(f.rgb.cols, K.width);
    EXPECT_EQ(blobOf(f, around.rgb).count, 0);
    EXPECT_EQ(blobOf(f, aroundC.rgb).count, 0);
  }
  // NaN pose: black frame, no depth.
  {
    Scene s;
    CameraPose bad = cam;
    bad.world_t_cam.x() = std::nan("");
    render(s, bad, K, &f);
    ASSERT_EQ(f.rgb.cols, K.width);
    EXPECT_EQ(cv::countNonZero(f.depth_mm), 0);
    EXPECT_EQ(cv::norm(f.rgb, cv::NORM_INF), 0);
    bad = cam;
    bad.world_R_cam(0, 0) = std::numeric_limits<double>::infinity();
    render(s, bad, K, &f);
    EXPECT_EQ(cv::norm(f.rgb, cv::NORM_INF), 0);
    bad = cam;
    bad.world_R_cam *= 2.0;  // not a rotation
    render(s, bad, K, &f);
    EXPECT_EQ(cv::norm(f.rgb, cv::NORM_INF), 0);
  }
  // Bad intrinsics: zero size gives an empty frame; fx = 0 or NaN a black one.
  {
    Scene s;
    Intrinsics k0 = K;
    k0.width = 0;
    render(s, cam, k0, &f);
    EXPECT_TRUE(f.rgb.empty());
    EXPECT_TRUE(f.depth_mm.empty());
    Intrinsics k1 = K;
    k1.fx = 0;
    render(s, cam, k1, &f);
    EXPECT_EQ(cv::norm(f.rgb, cv::NORM_INF), 0);
    k1.fx = std::nan("");
    render(s, cam, k1, &f);
    EXPECT_EQ(cv::norm(f.rgb, cv::NORM_INF), 0);
    render(s, cam, K, nullptr);  // no output: nothing happens
  }
  // Camera below the floor, and at a box corner.
  {
    Scene s;
    Box b;
    b.center = Vector3d(0.5, 0.5, 0.5);
    b.size = Vector3d(1, 1, 1);
    s.boxes = {b};
    render(s, CameraPose::horizontal(Vector3d(0, 0, -1), 0), K, &f);
    render(s, CameraPose::horizontal(Vector3d(0, 0, 0), deg(45)), K, &f);
    EXPECT_EQ(f.rgb.cols, K.width);
  }
}

TEST(RenderDepth, MaxDepthGivesNoReturnButColour) {
  Intrinsics K;
  Box wall;
  wall.center = Vector3d(25, 0, 1);
  wall.size = Vector3d(0.2, 30, 4);
  wall.rgb = cv::Vec3b(7, 77, 177);
  Scene s = emptyScene();
  s.boxes = {wall};
  s.max_depth = 20;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 1), 0);
  Frame f;
  render(s, cam, K, &f);
  EXPECT_EQ(f.rgb.at<cv::Vec3b>(240, 320), wall.rgb);
  EXPECT_EQ(f.depth_mm.at<uint16_t>(240, 320), 0);
  EXPECT_NEAR(f.depth_m.at<float>(240, 320), 24.9, 1e-4);
  s.max_depth = 30;
  render(s, cam, K, &f);
  EXPECT_EQ(f.depth_mm.at<uint16_t>(240, 320), 24900);
}

TEST(RenderFrame, ReusesBuffers) {
  Intrinsics K;
  Frame f;
  render(Scene{}, CameraPose::horizontal(Vector3d(0, 0, 0.5), 0), K, &f);
  const uchar* p = f.rgb.data;
  const uchar* q = f.depth_mm.data;
  render(Scene{}, CameraPose::horizontal(Vector3d(0, 0, 0.6), 1), K, &f);
  EXPECT_EQ(f.rgb.data, p);
  EXPECT_EQ(f.depth_mm.data, q);
  // A caller's non-continuous view of the right size is not written through.
  cv::Mat big(K.height + 10, K.width + 10, CV_8UC3, cv::Scalar::all(7));
  Frame roi;
  roi.rgb = big(cv::Rect(5, 5, K.width, K.height));
  render(Scene{}, CameraPose::horizontal(Vector3d(0, 0, 0.6), 1), K, &roi);
  EXPECT_EQ(cv::norm(roi.rgb, f.rgb, cv::NORM_INF), 0);
  EXPECT_EQ(cv::countNonZero(big.reshape(1) != 7), 0);
}

TEST(RenderDepth, SphereMatchesAnalyticWithin1mm) {
  Intrinsics K;
  Sphere ball;
  ball.center = Vector3d(1.8, 0.3, 0.11);
  ball.radius = 0.11;
  Scene s;
  s.spheres.push_back(ball);
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.4), deg(8));
  Frame f;
  render(s, cam, K, &f);
  int tested = 0, expected = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Vector3d d = rayDir(cam, K, u, v);
      const Vector3d o = cam.world_t_cam - ball.center;
      const double A = d.squaredNorm(), B = o.dot(d), C = o.squaredNorm() - 0.11 * 0.11;
      const double disc = B * B - A * C;
      const bool hit = disc >= 0;
      expected += hit;
      EXPECT_EQ(f.rgb.at<cv::Vec3b>(v, u) == ball.rgb, hit) << u << "," << v;
      if (hit && disc > 1e-3 * B * B) {
        EXPECT_NEAR(f.depth_mm.at<uint16_t>(v, u), (-B - std::sqrt(disc)) / A * 1000.0, 1.0);
        ++tested;
      }
    }
  EXPECT_GT(tested, 500);
  EXPECT_EQ(blobOf(f, ball.rgb).count, expected);
}

// Shading changes box/cylinder/sphere colours (by face orientation) but never depth, the
// floor, the plate or the dots.
TEST(RenderShading, ChangesColoursOnlyOfSolids) {
  Intrinsics K;
  Scene s;
  Box b;
  b.center = Vector3d(3, 0.8, 0.4);
  b.size = Vector3d(0.6, 0.6, 0.8);
  b.yaw = deg(35);
  b.rgb = cv::Vec3b(200, 200, 200);
  Cylinder cy;
  cy.base = Vector3d(3, -0.8, 0);
  cy.rgb = cv::Vec3b(200, 100, 100);
  Target tg;
  tg.center = Vector3d(3, 0, 0.5);
  tg.yaw = kPi;
  s.boxes = {b};
  s.cylinders = {cy};
  s.targets = {tg};
  const CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, 0.9), 0);
  Frame flat, lit;
  render(s, cam, K, &flat);
  s.shading = true;
  render(s, cam, K, &lit);
  EXPECT_EQ(cv::norm(flat.depth_mm, lit.depth_mm, cv::NORM_INF), 0);
  EXPECT_EQ(blobOf(flat, b.rgb).count > 1000, true);
  EXPECT_EQ(blobOf(lit, b.rgb).count, 0);  // every visible face is darkened by some factor
  for (int k = 0; k < 4; ++k)
    EXPECT_EQ(blobOf(flat, tg.dot_rgb[k]).count, blobOf(lit, tg.dot_rgb[k]).count);
  EXPECT_EQ(blobOf(flat, s.floor_rgb).count, blobOf(lit, s.floor_rgb).count);
  // Several box faces are visible, with different shades.
  std::set<std::array<int, 3>> shades;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u)
      if (flat.rgb.at<cv::Vec3b>(v, u) == b.rgb) {
        const cv::Vec3b c = lit.rgb.at<cv::Vec3b>(v, u);
        shades.insert({c[0], c[1], c[2]});
      }
  EXPECT_GE(shades.size(), 2u);  // the top (camera above it) is lit differently from the sides
}

// Seams between the faces of a box (and the diagonals of each face) leave no hole: every
// pixel centre well inside the projected silhouette is the box, at random oblique poses.
TEST(RenderRaster, BoxSilhouetteHasNoHoles) {
  Intrinsics K;
  K.width = 320;
  K.height = 240;
  K.fx = K.fy = 260;
  K.cx = 159.5;
  K.cy = 119.5;
  cv::RNG rng(12345);
  int totalInside = 0;
  for (int trial = 0; trial < 25; ++trial) {
    Box b;
    b.center = Vector3d(rng.uniform(1.0, 4.0), rng.uniform(-0.8, 0.8), rng.uniform(0.2, 1.0));
    b.size = Vector3d(rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0), rng.uniform(0.1, 1.0));
    b.yaw = rng.uniform(-kPi, kPi);
    b.rgb = cv::Vec3b(255, 0, 255);
    Scene s = emptyScene();
    s.boxes = {b};
    CameraPose cam = CameraPose::horizontal(Vector3d(0, 0, rng.uniform(0.2, 1.6)), 0);
    cam.world_R_cam =
        cam.world_R_cam *
        Eigen::AngleAxisd(rng.uniform(-0.4, 0.4), Vector3d::UnitX()).toRotationMatrix() *
        Eigen::AngleAxisd(rng.uniform(-0.3, 0.3), Vector3d::UnitZ()).toRotationMatrix();
    Frame f;
    render(s, cam, K, &f);
    std::vector<cv::Point2f> pts;
    const Eigen::Matrix3d Rb = Eigen::AngleAxisd(b.yaw, Vector3d::UnitZ()).toRotationMatrix();
    bool allFront = true;
    for (int k = 0; k < 8; ++k) {
      const Vector3d corner = b.center + Rb * Vector3d((k & 1 ? 0.5 : -0.5) * b.size.x(),
                                                       (k & 2 ? 0.5 : -0.5) * b.size.y(),
                                                       (k & 4 ? 0.5 : -0.5) * b.size.z());
      Vector2d uv;
      allFront = allFront && project(cam, K, corner, &uv);
      pts.emplace_back(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
    }
    ASSERT_TRUE(allFront);
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    int inside = 0, outsideDrawn = 0;
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const double dist = cv::pointPolygonTest(hull, cv::Point2f(u, v), true);
        const bool drawn = f.rgb.at<cv::Vec3b>(v, u) == b.rgb;
        if (dist > 0.02) {
          ++inside;
          EXPECT_TRUE(drawn) << "trial " << trial << " hole at " << u << "," << v;
        } else if (dist < -0.02) {
          outsideDrawn += drawn;
        }
      }
    EXPECT_EQ(outsideDrawn, 0) << "trial " << trial;
    if (::testing::Test::HasFailure()) return;
    totalInside += inside;
  }
  EXPECT_GT(totalInside, 20000);  // the boxes were actually in view
}

// A level camera takes the per-column cylinder path; a camera rolled by 1e-9 rad the generic
// per-pixel one. Both must give the same image (top cap seen from above included).
TEST(RenderDepth, CylinderLevelAndGenericPathsAgree) {
  Intrinsics K;
  Scene s = emptyScene();
  s.shading = true;
  Cylinder a, b;
  a.base = Vector3d(1.2, 0.3, 0.0);
  a.radius = 0.3;
  a.height = 0.9;  // top below the camera: cap visible
  b.base = Vector3d(2.5, -0.6, 0.2);
  b.radius = 0.2;
  b.height = 1.8;
  b.rgb = cv::Vec3b(30, 200, 90);
  s.cylinders = {a, b};
  const CameraPose level = CameraPose::horizontal(Vector3d(0, 0, 1.1), deg(-4));
  CameraPose rolled = level;
  rolled.world_R_cam =
      level.world_R_cam * Eigen::AngleAxisd(1e-9, Vector3d::UnitZ()).toRotationMatrix();
  Frame f1, f2;
  render(s, level, K, &f1);
  render(s, rolled, K, &f2);
  cv::Mat diff;
  cv::absdiff(f1.depth_mm, f2.depth_mm, diff);
  EXPECT_LE(cv::countNonZero(diff > 1), 10);  // at most a few silhouette pixels
  cv::Mat rgbDiff;
  cv::absdiff(f1.rgb, f2.rgb, rgbDiff);
  EXPECT_LE(cv::countNonZero(rgbDiff.reshape(1) > 2), 30);
  EXPECT_GT(cv::countNonZero(f1.depth_mm), 20000);
  // The cap is there: pixels below the horizon whose depth is that of the top plane.
  int cap = 0;
  for (int v = 0; v < K.height; ++v)
    for (int u = 0; u < K.width; ++u) {
      const Vector3d d = rayDir(level, K, u, v);
      const double sc = (0.9 - 1.1) / d.z();
      const Vector3d p = level.world_t_cam + sc * d;
      if (sc > 0 && (p.head<2>() - a.base.head<2>()).norm() < 0.29) {
        EXPECT_NEAR(f1.depth_mm.at<uint16_t>(v, u), sc * 1000.0, 1.0);
        ++cap;
      }
    }
  EXPECT_GT(cap, 100);
}

// Random scenes, including extreme sizes, far and near objects and cameras close to or
// inside primitives: never a crash, every depth in front of the near plane, depth_mm the
// rounded depth_m within max_depth, and colour and depth agree on what was drawn.
TEST(RenderDegenerate, RandomScenesKeepInvariants) {
  Intrinsics K;
  K.width = 96;
  K.height = 72;
  K.fx = K.fy = 80;
  K.cx = 47.5;
  K.cy = 35.5;
  cv::RNG rng(2024);
  auto pick = [&](double lo, double hi) { return rng.uniform(lo, hi); };
  auto scale = [&]() {  // 1e-6 .. 1e3, log-uniform
    return std::pow(10.0, pick(-6.0, 3.0));
  };
  Frame f;
  long drawn = 0;
  for (int trial = 0; trial < 150; ++trial) {
    Scene s;
    s.floor = rng.uniform(0, 2) == 1;
    s.max_depth = pick(0.5, 80.0);
    s.background_rgb = cv::Vec3b(1, 2, 3);
    const int n = rng.uniform(0, 6);
    for (int k = 0; k < n; ++k) {
      Box b;
      b.center = Vector3d(pick(-5, 5), pick(-5, 5), pick(-1, 3));
      b.size = Vector3d(scale(), scale(), scale());
      b.yaw = pick(-10, 10);
      s.boxes.push_back(b);
      Cylinder c;
      c.base = Vector3d(pick(-5, 5), pick(-5, 5), pick(-1, 2));
      c.radius = scale() * 0.1;
      c.height = scale();
      s.cylinders.push_back(c);
      Sphere sp;
      sp.center = Vector3d(pick(-5, 5), pick(-5, 5), pick(-1, 2));
      sp.radius = scale() * 0.1;
      s.spheres.push_back(sp);
      Target t;
      t.center = Vector3d(pick(-5, 5), pick(-5, 5), pick(0, 2));
      t.yaw = pick(-4, 4);
      t.square = scale() * 0.1;
      t.dot_radius = scale() * 0.01;
      s.targets.push_back(t);
    }
    CameraPose cam =
        CameraPose::horizontal(Vector3d(pick(-5, 5), pick(-5, 5), pick(-0.5, 3)), pick(-4, 4));
    cam.world_R_cam = cam.world_R_cam *
                      Eigen::AngleAxisd(pick(-1.5, 1.5), Vector3d::UnitX()).toRotationMatrix() *
                      Eigen::AngleAxisd(pick(-3, 3), Vector3d::UnitZ()).toRotationMatrix();
    render(s, cam, K, &f);
    ASSERT_EQ(f.rgb.cols, K.width);
    for (int v = 0; v < K.height; ++v)
      for (int u = 0; u < K.width; ++u) {
        const float z = f.depth_m.at<float>(v, u);
        const int mm = f.depth_mm.at<uint16_t>(v, u);
        ASSERT_TRUE(std::isfinite(z));
        if (z == 0) {
          ASSERT_EQ(mm, 0);
          ASSERT_EQ(f.rgb.at<cv::Vec3b>(v, u), s.background_rgb) << trial;
          continue;
        }
        ASSERT_GE(z, s.near_clip * 0.999) << trial;
        ++drawn;
        const double want = std::round(z * 1000.0);
        if (want <= s.max_depth * 1000.0 && want <= 65535)
          ASSERT_EQ(mm, want) << trial;
        else
          ASSERT_EQ(mm, 0) << trial;
      }
  }
  EXPECT_GT(drawn, 100000);  // the scenes were not empty
}

// imageColumns() gives the drawn horizontal extent: for a cylinder seen by a level camera
// the first and last drawn columns bracket the analytic tangent columns within a pixel;
// for a box the extent of its corners.
TEST(RenderGroundTruth, ImageColumnsMatchDrawnPixels) {
  Intrinsics K;
  const CameraPose cam = CameraPose::horizontal(Vector3d(0.2, -0.1, 0.5), deg(12));
  Cylinder cy;
  cy.base = Vector3d(2.0, 0.6, 0);
  cy.radius = 0.25;
  cy.height = 1.5;
  cy.rgb = cv::Vec3b(1, 200, 1);
  Box b;
  b.center = Vector3d(3.0, -0.2, 0.4);
  b.size = Vector3d(0.4, 0.3, 0.8);
  b.yaw = deg(30);
  b.rgb = cv::Vec3b(200, 1, 1);
  Scene s = emptyScene();
  s.cylinders = {cy};
  s.boxes = {b};
  Frame f;
  render(s, cam, K, &f);
  for (int which = 0; which < 2; ++which) {
    double lo = 0, hi = 0;
    ASSERT_TRUE(which ? imageColumns(b, cam, K, &lo, &hi) : imageColumns(cy, cam, K, &lo, &hi));
    const Blob blob = blobOf(f, which ? b.rgb : cy.rgb);
    ASSERT_GT(blob.count, 100);
    // Drawn columns are the pixel centres inside [lo, hi].
    EXPECT_EQ(blob.umin, static_cast<int>(std::ceil(lo))) << which;
    EXPECT_EQ(blob.umax, static_cast<int>(std::floor(hi))) << which;
  }
  double lo, hi;
  EXPECT_FALSE(imageColumns(cy, CameraPose::horizontal(Vector3d(2.0, 0.6, 0.5), 0), K, &lo, &hi));
  EXPECT_FALSE(imageColumns(b, CameraPose::horizontal(Vector3d(0, 0, 0.5), kPi), K, &lo, &hi));
}

// Dots seen by a pitched and rolled camera (generic, non-level path) still land on their
// analytic projections.
TEST(RenderTarget, DotCentroidsWithTiltedCamera) {
  Intrinsics K;
  Target tg;
  tg.center = Vector3d(2.0, 0.3, 0.3);
  tg.yaw = kPi - deg(25);
  for (double pitch : {-0.25, 0.1}) {
    for (double roll : {-0.15, 0.08}) {
      CameraPose cam = CameraPose::horizontal(Vector3d(0, 0.1, 0.6), deg(8));
      cam.world_R_cam = cam.world_R_cam *
                        Eigen::AngleAxisd(pitch, Vector3d::UnitX()).toRotationMatrix() *
                        Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
      Scene s;
      s.targets.push_back(tg);
      Frame f;
      render(s, cam, K, &f);
      const auto c = tg.dotCenters();
      for (int k = 0; k < 4; ++k) {
        Vector2d uv;
        ASSERT_TRUE(project(cam, K, c[k], &uv));
        const Blob b = blobOf(f, tg.dot_rgb[k]);
        ASSERT_GT(b.count, 20) << pitch << " " << roll;
        EXPECT_LT((b.centroid - uv).norm(), 0.5) << pitch << " " << roll << " dot " << k;
      }
    }
  }
}
