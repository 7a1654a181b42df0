// CPU z-buffer renderer for the cart camera (no OpenGL on these machines): projects
// primitives through the pinhole model and rasterizes colour + depth.
//
// Frames: world x/y on the floor, z up. Camera frame: z along the optical axis, x right,
// y down. Depth values are the camera-frame z of the nearest surface.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace ms::render {

struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
};

/// Camera pose: world_R_cam maps camera-frame vectors to the world; world_t_cam is the
/// optical centre in the world.
struct CameraPose {
  Eigen::Matrix3d world_R_cam = Eigen::Matrix3d::Identity();
  Eigen::Vector3d world_t_cam = Eigen::Vector3d::Zero();
  /// A horizontal camera at `centre` looking along heading `yaw` (world, CCW from x).
  static CameraPose horizontal(const Eigen::Vector3d& centre, double yaw);
};

struct Box {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world, centre of the box
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    // lx, ly, lz (before yaw)
  double yaw = 0;
  cv::Vec3b rgb{128, 128, 128};
};

/// A vertical cylinder standing on z = base.z().
struct Cylinder {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // centre of the bottom disc
  double radius = 0.2, height = 0.5;
  cv::Vec3b rgb{128, 128, 128};
};

/// A sphere (e.g. the ball).
struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.11;
  cv::Vec3b rgb{255, 140, 0};
};

/// A vertical plate with four coloured dots at the corners of a square. The plate's front
/// faces the direction `yaw` (its outward normal); the dots, seen from the front, are in
/// the order top-left, top-right, bottom-right, bottom-left.
struct Target {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // centre of the dot square, world
  double yaw = 0;
  double square = 0.2;  // side of the dot square, m
  double dot_radius = 0.02;
  double plate_margin = 0.06;  // plate extends this far beyond the dots
  cv::Vec3b plate_rgb{255, 255, 255};
  std::array<cv::Vec3b, 4> dot_rgb{cv::Vec3b{255, 0, 0}, cv::Vec3b{0, 255, 0}, cv::Vec3b{0, 0, 255},
                                   cv::Vec3b{255, 255, 0}};
  /// World positions of the dot centres in the order above.
  std::array<Eigen::Vector3d, 4> dotCenters() const;
};

struct Scene {
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Target> targets;
  std::vector<Sphere> spheres;
  bool floor = true;  // z = 0 plane
  cv::Vec3b floor_rgb{90, 110, 90};
  cv::Vec3b background_rgb{40, 40, 60};
  double max_depth = 20.0;  // beyond: depth 0 (no return)
  double near_clip = 0.01;  // m; nothing closer to the optical centre (camera z) is drawn
  /// Lambert shading of boxes, cylinders and spheres by a fixed light (ambient 0.55), for
  /// images people look at; off by default so every surface is exactly its rgb. The floor,
  /// target plates and dots are never shaded.
  bool shading = false;
};

struct Frame {
  cv::Mat rgb;       // CV_8UC3, RGB order
  cv::Mat depth_mm;  // CV_16UC1, millimetres, 0 = nothing
  /// CV_32FC1 camera-frame z in metres of the nearest surface, 0 = nothing; not limited by
  /// max_depth (the unquantized z-buffer, for tests and ground truth).
  cv::Mat depth_m;
};

/// Renders the scene; reuses out's buffers when the size matches.
void render(const Scene& scene, const CameraPose& cam, const Intrinsics& K, Frame* out);

/// Ground truth about one target dot in a rendered frame.
struct DotView {
  Eigen::Vector2d uv{0, 0};  // analytic projection of the dot centre (valid when in_front)
  double depth = 0;          // camera-frame z of the dot centre
  bool in_front = false;     // in front of the camera
  bool in_image = false;     // the centre's nearest pixel is inside the image
  bool visible = false;      // in the image, seen from the plate's front, centre pixel not hidden
  /// Fraction of 17 sample points (centre + 16 on a circle of 0.9 dot radius) that are in
  /// the image and not hidden by anything (1 = the whole dot is seen).
  double visible_fraction = 0;
};

/// Per-dot visibility of `target` in `frame` (rendered from `cam`, `K`): a point counts as
/// not hidden when the frame's depth_m at its nearest pixel is within 1 mm of the plate's
/// depth on that pixel's ray.
std::array<DotView, 4> targetView(const Target& target, const CameraPose& cam, const Intrinsics& K,
                                  const Frame& frame);

/// Horizontal image extent [u_min, u_max] (px, unclipped to the image) of a primitive's
/// projection, for ground truth on occluder borders. Box: over its 8 corners. Cylinder: over
/// the two generator lines tangent as seen from the camera (exact for a level camera, whose
/// image columns are vertical in the world; ignores the caps when the camera is tilted).
/// False when a used point is not in front of the camera, the camera is inside the
/// primitive, or the input is invalid.
bool imageColumns(const Box& box, const CameraPose& cam, const Intrinsics& K, double* u_min,
                  double* u_max);
bool imageColumns(const Cylinder& cyl, const CameraPose& cam, const Intrinsics& K, double* u_min,
                  double* u_max);

/// Analytic pinhole projection of a world point (pixel coordinates, u right, v down);
/// returns false when the point is behind the camera.
bool project(const CameraPose& cam, const Intrinsics& K, const Eigen::Vector3d& world,
             Eigen::Vector2d* uv, double* depth = nullptr);

}  // namespace ms::render
