#pragma once
// The segment family's host side: foreground/background segmentation of one camera's frames
// (paper 000 §2.2.1) as two kernels in a frame graph, plus the reference and the options.
//
// 1. segment.bnn, the per-pixel Background Neural Network after Culibrk et al. (IEEE TNN 2007):
//    a probabilistic neural network per pixel whose K pattern neurons each store a colour
//    pattern; a pattern neuron's activation is a Parzen-window (Gaussian kernel) of the distance
//    between the input and its pattern; the background summation neuron adds the activations
//    weighted by each pattern's connection weight (the probability that the pattern is
//    background); the output neuron compares with the foreground summation neuron. Online,
//    winner-take-all learning: the most activated neuron's weight moves towards 1 with learning
//    rate beta, the others decay towards 0; when no neuron fires above a threshold, the weakest
//    pattern is replaced by the input.
// 2. segment.spatial, the spatial-coherence network: a neighbourhood layer over the first
//    network's foreground probabilities (3x3 weights 1 2 1 / 2 4 2 / 1 2 1) with a sigmoid
//    output, one or more iterations, the last also binarizing to the silhouette.
// 0. Changing light (both experimental, off by default; SegmentOptions says why), from
//    segment.gain's per-tile statistics of the pixels the model is sure are background:
//    segment.compensate divides a smooth per-channel gain field out of the frame, so the
//    networks learn and judge in the compensated frame; segment.event detects a light that
//    changed at once over the view, in which frame segment.bnn re-learns the background that
//    was background a frame before (segment_params.h).
//    Moving textures (both experimental, off by default; SegmentOptions says why): blends of two
//    held patterns are background by one more neuron and reported unknown, and the own-output
//    weight gate lets a pixel the spatial network fills reinforce the pattern that explains it.
// 3. segment.abstain (optional, CameraNodeOutputs::abstention): the background pixels the camera
//    cannot vouch for, by rules on the model and the pixel alone (SegmentOptions states them).
//    They never vote free in the octree, so a rule can only make the reconstruction more
//    conservative: it turns "background" into "no judgement", never "foreground" into anything.
//
// Taken from Culibrk's BNN (structure as in the TNN paper's abstract and the authors' later GPU
// paper: per-pixel stored feature patterns, Parzen estimate, two summation neurons and an output
// neuron, weights as background probabilities updated with a learning rate, replacement of the
// weakest pattern): the network's shape and its learning scheme. The full texts were not at
// hand, so these details are our choices, measured on the synthetic sequences (bench/README.md):
//  - features: the pixel's RGB only; K = 3 patterns; kernel width sigma = 10 levels;
//  - the Gaussian is approximated by (1 - d^2 / 16 sigma^2)^8 in integers (segment_core.h);
//  - the foreground summation neuron has a constant input F (a uniform foreground density), so
//    P(fg | x) = F / (F + sum_k w_k a_k), F = 0.05;
//  - a neuron fires at activation >= 0.02 (about 2.5 sigma); the replacement gets weight 1/64;
//  - the winner's stored colour follows the input (1/8 of the way, >= 1 level) while the pixel is
//    judged background, which tracks lighting and colour drift without replacing patterns;
//  - weights are 16-bit fixed point, colours 8-bit: 5 bytes per pattern, 15 bytes per pixel.
// From paper 000: adaptive online learning (pixels judged foreground learn at beta_slow, with a
// time constant of 30 minutes, background pixels at beta_fast, 4 s: setFrameRate); "judged foreground" = the network's own
// output or the previous frame's final silhouette, so the spatial net's filling also protects a
// person standing still), start-up learning from the first frames while the robot moves, no
// learning inside the robot's occlusion mask, and a hue model of the robot's uniform colour
// there. Our addition: inside the mask a pixel is foreground only if neither the hue model nor
// the background model explains it, so the conservative mask's margin does not become
// foreground.
#include <array>
#include <cstdint>
#include <vector>

#include "engine/frame_graph.h"
#include "segment/segment_params.h"

namespace hg {

struct SegmentOptions {
  uint32_t patterns = 3;         // K, 1..4
  double sigma = 10;             // kernel width, 8-bit levels, 2..36
  double activationMin = 0.02;   // a pattern neuron fires at or above this activation
  double fgPrior = 0.05;         // F
  double betaFast = 1.0 / 32;    // learning rate while judged background (per frame; 8 fps)
  double betaSlow = 1.0 / 14400; // learning rate while judged foreground
  double newWeight = 1.0 / 64;
  double firstWeight = 0.5;
  uint32_t followShift = 3;
  uint32_t trainingFrames = 12;  // start-up frames learned as background everywhere
  uint32_t fgThreshold = 128;    // of 255
  uint32_t spatialIterations = 2;  // 0: the BNN's output is binarized directly
  double spatialGain = 10;       // sigmoid slope over the neighbourhood mean in [0, 1]
  double spatialCentre = 0.45;   // below 0.5: ties go to foreground (the conservative side)
  // Robot hue model; without it every pixel is treated as outside the robot.
  bool robotHue = false;
  std::array<uint8_t, 3> robotColour{242, 140, 26};
  double hueToleranceDeg = 30;  // wide enough for highlights clipped towards yellow
  double saturationMin = 0.55;
  uint32_t valueMin = 40;
  // Abstention (segment.abstain): a pixel the silhouette calls background is reported "cannot
  // tell" where its final foreground probability (after the spatial network) is at least
  // abstainProbability: its background patterns explain the colour only weakly (recently
  // learned or changed, or grazed at the kernel's edge), or its neighbours are foreground; or
  // where every channel of its strongest background pattern is below darkLevel (in the dark a
  // person and the background are closer than the kernel width at the sensor's noise), or where
  // two of its channels are at least clipLevel (a background at the sensor's full scale in two
  // channels leaves one to tell colours apart, and a person's lit skin or shirt clips to the same
  // two). None looks at where a person is. 1 / 0 / 256 turn a rule off.
  // And where the pixel is farther than abstainDistance levels (RGB) from every pattern held with
  // a weight of at least 1/4: background by the kernel's wide reach only, as a person of a
  // similar colour is (0: off).
  double abstainProbability = 0.02;
  uint32_t darkLevel = 64;
  uint32_t clipLevel = 250;
  double abstainDistance = 0;
  // The light statistics (segment.gain) are taken over tiles of gainTile pixels a side (a power
  // of two, 8..128; 0: none), when gainCompensation or lightEvents needs them. Gain compensation
  // (segment.compensate) divides the tiles' smooth gain field out of the frame. Off by default:
  // as measured (bench/README.md, "Changing light") the field co-adapts with the model and moving
  // shadows capture tiles, so it costs precision in steady light and is not yet safe.
  uint32_t gainTile = 64;
  bool gainCompensation = false;
  // Light events (segment.event; needs gainTile): in a frame where the light changed at once over
  // much of the view, the pixels that were background the frame before and are their pattern
  // relit are re-learned (segment_params.h states the rule). Off by default: measured on
  // bench/scenes/lamp_switch it halves the excess but the dimmed, re-learned background then
  // lets person voxels come out free (bench/README.md, "Changing light").
  bool lightEvents = false;
  // Blends (segment_core.h, segBlendDistance2): a colour no pattern neuron fires for, but which
  // lies within the firing radius of the mix of two patterns both held with at least blendWeight
  // and farther apart than that radius, is what a pixel straddling an edge between two background
  // surfaces records, as a swaying texture (foliage, a curtain, water) sweeps its edges across the
  // pixel. It is classified with one more pattern neuron at the mix, of weight blendWeight, and
  // the model keeps its patterns; the abstention pass reports such a pixel unknown (background by
  // a blend only), so it never votes free. 0: off. Off by default: measured (bench/README.md,
  // "Dynamic backgrounds") it lifts F on swaying textures but reports some camouflaged person
  // pixels unknown, and the abstention pass's blend test costs time.
  double blendWeight = 0;
  // The learning gate of the weights: the paper slows all learning of a pixel judged foreground
  // (its own output, or the previous frame's silhouette). With weightGateOwn a pixel that is
  // foreground by the previous silhouette alone, whose own patterns explain its colour, reinforces
  // the pattern that explains it at the fast rate (its colours still do not follow the input, and a
  // colour no pattern explains is still learned at the slow rate): on a swaying texture the
  // spatial network's filling otherwise freezes the model of every pixel it fills.
  bool weightGateOwn = false;

  // Learning rates and start-up for a frame rate: background pixels adapt with a time constant of
  // 4 s, pixels judged foreground with one of 30 minutes (a new colour that stays, a person
  // standing still or a ghost, takes about a minute to become background), start-up 1.5 s.
  void setFrameRate(double fps);
  void validate() const;  // InputError naming the bad option
};

// Words of the model buffer per group of four pixels, and its bytes for `pixels` pixels.
uint32_t segmentGroups(uint32_t pixels);
size_t segmentModelBytes(const SegmentOptions& options, uint32_t pixels);
double segmentModelBytesPerPixel(const SegmentOptions& options);

// The parameter block for frame `frame` (0 = initialise) of a sequence.
SegmentBnnParams segmentBnnParams(const SegmentOptions& options, uint32_t width, uint32_t height, uint64_t frame,
                                  bool hasMask);
// Whether the options need segment.gain's tile statistics, and the gain buffer's words.
bool segmentGainStats(const SegmentOptions& options);
size_t segmentGainWords(const SegmentOptions& options, uint32_t width, uint32_t height);
SegmentAbstainParams segmentAbstainParams(const SegmentOptions& options, uint32_t width, uint32_t height);
// segment.gain's and segment.compensate's block; tilesX * tilesY tiles of HG_SEGMENT_GAIN_WORDS.
SegmentGainParams segmentGainParams(const SegmentOptions& options, uint32_t width, uint32_t height, uint64_t frame,
                                    bool hasMask);
// The spatial network's sigmoid: 256 bytes, table[mean] = 255 / (1 + exp(-gain (mean/255 - c))).
std::vector<uint8_t> segmentSigmoidTable(const SegmentOptions& options);

// The reference kernels over a whole frame on the calling thread. Buffers are in the layout of
// segment_params.h (byte planes padded to whole groups of four pixels). prevSilhouette and mask
// may be null.
// gains: the gain buffer (read when p.lightEvent), may be null otherwise.
void segmentBnnReference(const SegmentBnnParams& p, const uint8_t* rgb, const uint8_t* mask,
                         const uint8_t* prevSilhouette, uint32_t* model, const uint32_t* gains, uint8_t* prob);
void segmentEventReference(const SegmentGainParams& p, uint32_t* gains);
void segmentSpatialReference(const SegmentSpatialParams& p, const uint8_t* in, const uint8_t* table,
                             uint8_t* out, uint8_t* silhouette);
// gains may be null when p.tileShift is 0.
void segmentAbstainReference(const SegmentAbstainParams& p, const uint8_t* rgb, const uint32_t* model,
                             const uint8_t* probability, const uint8_t* silhouette, const uint32_t* gains,
                             uint8_t* abstain);
void segmentGainReference(const SegmentGainParams& p, const uint8_t* rgb, const uint8_t* mask,
                          const uint8_t* prevSilhouette, const uint32_t* model, uint32_t* gains);
void segmentCompensateReference(const SegmentGainParams& p, const uint8_t* rgb, const uint32_t* gains, uint8_t* out);

// Pixel i's patterns from a model buffer (segment_params.h layout; plane = the padded pixel count).
struct SegPixel;
SegPixel segmentLoadPixel(const uint8_t* model, size_t plane, uint32_t patterns, size_t i);

// The whole family's reference over a sequence, what the device pipelines are checked against:
// the BNN, the spatial iterations, the silhouette and the abstention mask, frame after frame,
// with the model held on the host. Inputs are unpadded (width * height pixels).
class SegmentReference {
 public:
  SegmentReference(const SegmentOptions& options, uint32_t width, uint32_t height);
  void run(const uint8_t* rgb, const uint8_t* mask);  // mask may be null
  const std::vector<uint8_t>& probability() const { return probability_; }  // padded to groups
  const std::vector<uint8_t>& silhouette() const { return silhouette_; }    // padded to groups
  const std::vector<uint8_t>& abstention() const { return abstention_; }    // padded to groups
  const std::vector<uint32_t>& model() const { return model_; }
  const std::vector<uint32_t>& gains() const { return gains_; }  // empty without compensation
  const std::vector<uint8_t>& frame() const { return rgb_; }     // the frame segmented (compensated)
  uint64_t framesSeen() const { return frame_; }

 private:
  SegmentOptions options_;
  uint32_t width_, height_;
  std::vector<uint32_t> model_, gains_;
  std::vector<uint8_t> raw_, rgb_, mask_, probability_, silhouette_, abstention_, scratch_, table_;
  uint64_t frame_ = 0;
};

struct SegmentHandles {
  ResourceHandle frame;           // the frame the networks saw (compensated, or the input)
  ResourceHandle gains;           // this frame's corrections (invalid without compensation)
  ResourceHandle probability;     // final foreground probability
  ResourceHandle silhouette;      // the history resource's version written this frame
  ResourceHandle bnnProbability;  // the per-pixel network's probability, before the spatial one
  ResourceHandle model;           // the model's version after this frame's update
};

// Adds the passes "<prefix>.bnn" and "<prefix>.spatial<i>" that segment `frame` (packed RGB,
// padded to whole groups) into the history resource `silhouette` (one byte per pixel, padded),
// learning in the persistent resource `model` (segmentModelBytes). `mask` may be invalid (no
// robot). `table` holds the sigmoid table (256 bytes). `frameIndex` is read when the pass runs:
// the sequence's frame number, which selects start-up and initialisation.
SegmentHandles addSegmentPasses(FrameGraph& graph, const std::string& prefix, const SegmentOptions& options,
                                uint32_t width, uint32_t height, ResourceHandle frame, ResourceHandle mask,
                                ResourceHandle model, ResourceHandle table, ResourceHandle silhouette,
                                const uint64_t* frameIndex);

// Adds "<prefix>.abstain": the abstention mask (one byte per pixel, padded, 0 / 255) of a frame
// from what the passes addSegmentPasses added wrote (the frame they saw, the model's version after
// them, their probability, silhouette and gains).
ResourceHandle addSegmentAbstainPass(FrameGraph& graph, const std::string& prefix, const SegmentOptions& options,
                                     uint32_t width, uint32_t height, const SegmentHandles& seg);

}  // namespace hg
