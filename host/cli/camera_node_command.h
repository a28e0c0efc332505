#pragma once
// `hullgraph camera-node`: one camera PC of paper 000 section 2.2.1 as a process: it replays its
// camera of a dataset (lockstep, frame by frame as the server asks, or live, at the dataset's
// frame rate on the wall clock), segments every frame, and serves the latest result to the
// server's pulls over ZeroMQ (host/net/camera_endpoint.h).
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"
#include "host/cli/reconstruct_command.h"

namespace hg {

struct CameraNodeArgs {
  ReconstructArgs segmentation;  // the dataset, backend, silhouettes and segmentation options
  uint32_t camera = 0;
  // The camera's frames from elsewhere than the dataset (its rig, robot and joint log still come
  // from it): a video file, or a folder of NNNNNN.png / .jpg.
  std::string video, images;
  std::string listen = "tcp://127.0.0.1:5600", codec = "zstd";
  bool lockstep = false;
  // Live: the wall-clock time (s since the epoch, system clock) of the dataset's frame 0; every
  // node of a rig is given the same, so their frames are captured together (0: the frame time of
  // the server's first pull, which every node receives alike).
  double epoch = 0;
  // Live: hold each result this long after its capture before serving it (a slow camera PC, for
  // the time rule's tests).
  double delayMs = 0;
  // Live: the robot controller's joint-state publisher (host/net/joint_state_feed.h); empty: the
  // recording's joint angles.
  std::string robotState;
  int announceFd = -1;  // write the bound endpoint and a newline here once listening
};

CLI::App* addCameraNodeCommand(CLI::App& app, CameraNodeArgs& args);
int runCameraNode(const CameraNodeArgs& args, const BackendOptions& backend, int threads);

}  // namespace hg
