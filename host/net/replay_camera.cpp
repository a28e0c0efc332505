#include "host/net/replay_camera.h"

#include "engine/error.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/segment/camera_node.h"
#include "host/server/workcell.h"

namespace hg {

ReplayCamera::ReplayCamera(Device& device, const DatasetScene& d, uint32_t camera, const std::string& silhouettes,
                             const SegmentOptions& options, bool abstain, uint32_t abstainLevel)
    : d_(d), camera_(camera), gt_(silhouettes == "gt"), abstain_(abstain && silhouettes != "gt"), abstainLevel_(abstainLevel) {
  if (camera >= d.cameras.size())
    throw InputError("--camera " + std::to_string(camera) + ": the dataset has " + std::to_string(d.cameras.size()) + " cameras");
  if (silhouettes != "gt" && silhouettes != "segment")
    throw InputError("a camera node's silhouettes are segment or gt, not '" + silhouettes + "'");
  if (gt_ && !d.dataset.hasGroundTruth) throw InputError(d.dataset.dir + ": gt silhouettes need a dataset with ground truth");
  const Camera& cam = d.cameras[camera];
  calibration_ = calibrationId(cam);
  if (!gt_) {
    // The mask as the in-process run renders it for this camera (the server's raster options).
    masks_ = std::make_unique<OcclusionPipeline>(device, std::vector<Camera>{cam}, d.scene.robot, octreeRobotMaskOptions(),
                                                 nullptr, /*keepMasks=*/true, MaskSource::Raster, /*pyramids=*/false);
    CameraNodeOutputs out;
    out.silhouette = true;
    out.abstention = abstain_;
    node_ = std::make_unique<CameraNode>(device, cam.width, cam.height, options, true, out);
  }
}

ReplayCamera::~ReplayCamera() = default;

uint32_t ReplayCamera::frames() const { return d_.dataset.frameCount; }

CameraMessage ReplayCamera::frame(uint32_t f) {
  if (f >= d_.dataset.frameCount) throw InputError("camera node: the dataset ends at frame " + std::to_string(d_.dataset.frameCount - 1));
  return frame(f, d_.dataset.joints[f].q);
}

CameraMessage ReplayCamera::frame(uint32_t f, const std::vector<double>& q) {
  if (f < next_) throw InputError("camera node: frame " + std::to_string(f) + " asked, " + std::to_string(next_) + " is next");
  if (f >= d_.dataset.frameCount) throw InputError("camera node: the dataset ends at frame " + std::to_string(d_.dataset.frameCount - 1));
  next_ = f + 1;
  const Camera& cam = d_.cameras[camera_];
  CameraMessage m;
  m.camera = uint16_t(camera_);
  m.calibration = calibration_;
  m.sequence = f;
  m.captureTime = d_.dataset.joints[f].time;
  if (q.size() != d_.scene.robot.dof())
    throw InputError("camera node: a pose of " + std::to_string(q.size()) + " joints for a robot of " +
                     std::to_string(d_.scene.robot.dof()));
  m.q = q;
  if (gt_) {
    const std::vector<uint8_t> grown = growMask(readGtMask(d_.dataset, camera_, f, "person"), cam.width, cam.height);
    const QuadtreeLayout layout(cam.width, cam.height);
    gtPyramid_ = QuadtreePyramid(layout, quadtreeReference(layout, grown.data(), gtPyramid_.words().empty() ? nullptr : gtPyramid_.words().data()));
    m.silhouette = gtPyramid_;
    return m;
  }
  const RgbImage img = readDatasetFrame(d_.dataset, camera_, f);
  masks_->run(m.q);
  node_->step(img.rgb.data(), masks_->mask(0).data());
  m.silhouette = node_->pyramid();
  if (abstain_) m.abstain = abstainLevel_ ? node_->abstentionPyramid().coarsened(abstainLevel_, nullptr) : node_->abstentionPyramid();
  return m;
}

}  // namespace hg
