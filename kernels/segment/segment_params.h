// Parameter blocks and buffer layout of the segment family (paper 000 section 2.2.1), shared by the
// GLSL, OpenCL C and C++ implementations. Every quantity is an integer, so all three backends
// produce the same bytes; segment.h documents the algorithm and its choices.
//
// Pixels are numbered row-major (i = y * width + x). Kernels work on groups of four consecutive
// pixels, one 32-bit word of every byte plane; buffers are padded to whole groups.
//   frame:      packed 8-bit RGB, 3 bytes per pixel (12 bytes = 3 words per group)
//   robot mask: 1 byte per pixel, non-zero = the robot's occlusion mask covers the pixel
//   silhouette: 1 byte per pixel, 0 or 255 (the previous frame's is the learning gate)
//   probability:1 byte per pixel, foreground probability * 255
//   model:      K patterns; pattern k has three colour planes (R, G, B; 1 byte per pixel) at
//               words (3k + c) * groups and a weight plane (16 bits per pixel, two words per
//               group) at words (3K + 2k) * groups. 5 bytes per pattern and pixel.
#ifndef HG_SEGMENT_PARAMS_H
#define HG_SEGMENT_PARAMS_H
#include "common/hg_shared.h"

#define HG_SEGMENT_LOCAL_X 64
#define HG_SEGMENT_MAX_PATTERNS 4

// segment.bnn: buffers 0 frame, 1 robot mask, 2 previous silhouette, 3 model (read-write),
// 4 probability (out), 5 the gain buffer (segment.event's word; read with lightEvent). One
// invocation per group of four pixels.
HG_STRUCT(SegmentBnnParams) {
  hg_uint pixels;         // width * height
  hg_uint groups;         // ceil(pixels / 4): words per byte plane
  hg_uint patterns;       // K, 1..HG_SEGMENT_MAX_PATTERNS
  hg_uint clampDiff;      // per-channel differences are clamped here (3 * clampDiff^2 < 65536)
  hg_uint kernelMul;      // u = d^2 * kernelMul / 65536 = d^2 / (16 sigma^2)
  hg_uint activationMin;  // a pattern neuron "fires" at activation >= this (of 65535)
  hg_uint fgPrior;        // the foreground summation neuron's constant input (of 65535)
  hg_uint betaFast;       // learning rate of pixels judged background (of 65536)
  hg_uint betaSlow;       // learning rate of pixels judged foreground (of 65536)
  hg_uint newWeight;      // weight of a pattern that replaces the weakest one (of 65535)
  hg_uint firstWeight;    // weight of the first frame's pattern (of 65535)
  hg_uint followShift;    // a background winner's colour moves 1/2^shift of the way (>= 1 level)
  hg_uint firstFrame;     // 1: initialise the model from this frame
  hg_uint training;       // 1: start-up learning, every pixel outside the robot judged background
  hg_uint hasPrevious;    // 0: no previous silhouette (treated as all background)
  hg_uint fgThreshold;    // probability >= this is foreground (learning gate, binarization)
  hg_int robotX;          // the robot's hue direction in the opponent plane, |(x, y)| ~ 256
  hg_int robotY;
  hg_uint hueTan;         // hue within atan(hueTan / 256) of the robot's
  hg_uint satMin;         // saturation (max - min) / max >= satMin / 256
  hg_uint valueMin;       // max channel >= valueMin (darker pixels have no reliable hue)
  hg_uint hasMask;        // 0: no robot mask bound (buffer 1 is not read)
  hg_uint lightEvent;     // 1: buffer 5 holds segment.event's word at eventWord (else not read)
  hg_uint eventWord;
  // Blends (segment_core.h, segBlendDistance2): an input no pattern neuron fires for, within
  // sqrt(blendD2) levels of the segment between two patterns held with weight >= blendWeightMin
  // and more than sqrt(blendSep2) apart, is classified with one more neuron there (weight
  // blendWeightMin) and leaves the model as it is. blendWeightMin 0: off.
  hg_uint blendWeightMin;
  hg_uint blendSep2;
  hg_uint blendD2;
  // 1: the weights learn at the slow rate only where the network's own output is foreground (a
  // pixel foreground by the previous silhouette alone reinforces the pattern that explains it
  // at the fast rate; its colours still do not follow the input). 0: the paper's gate.
  hg_uint weightGateOwn;
};

// segment.spatial: buffers 0 probability in, 1 probability out, 2 sigmoid table (256 bytes),
// 3 silhouette out (written when writeSilhouette). One invocation per group of four pixels.
// out = table[(sum of the 3x3 neighbourhood with weights 1 2 1 / 2 4 2 / 1 2 1 + 8) / 16],
// edges clamped.
HG_STRUCT(SegmentSpatialParams) {
  hg_uint width;
  hg_uint height;
  hg_uint pixels;
  hg_uint groups;
  hg_uint writeSilhouette;
  hg_uint fgThreshold;
  hg_uint passThrough;  // 1: out = in (no spatial network; binarize only)
  hg_uint pad1;
};

// segment.abstain: buffers 0 frame, 1 model (after this frame's update), 2 the final foreground
// probability, 3 silhouette, 4 abstention mask out (0 / 255). One invocation per group of four
// pixels. A pixel the silhouette calls background abstains (the camera cannot tell it from
// background) where the final probability is at least probMin; where the pixel is farther than
// sqrt(looseMin2) levels from every pattern the model holds with weight (background by the wide
// kernel only); or where every channel of the model's strongest background pattern is below
// darkMax, or two of them at least clipMin (segment.h states the rules and why they are
// conservative).
// With gain compensation (tileShift != 0, buffer 5 the gains of segment.gain) the dark and clip
// rules test the pattern as the sensor delivers it now: each channel divided by the pixel's
// correction factor.
HG_STRUCT(SegmentAbstainParams) {
  hg_uint pixels;
  hg_uint groups;
  hg_uint patterns;
  hg_uint probMin;    // of 255; 256: the rule is off
  hg_uint darkMax;    // 0: the rule is off
  hg_uint clipMin;    // 256: the rule is off
  hg_uint looseMin2;  // squared RGB distance; 0xFFFFFFFF: the rule is off
  hg_uint weightMin;  // patterns below this weight (of 65535) do not vouch for a colour
  hg_uint width;
  hg_uint tileShift;  // 0: no gain compensation (buffer 5 is not read)
  hg_uint tilesX;
  hg_uint tilesY;
  // With blends on (blendWeightMin != 0, the BNN's values): a background pixel that lies more
  // than sqrt(blendD2) from every pattern held with weight >= blendWeightMin and within it of a
  // blend of two of them is background by a blend only, and abstains.
  hg_uint blendWeightMin;
  hg_uint blendSep2;
  hg_uint blendD2;
};

// Gain compensation: the frame is divided by a smooth per-channel gain field before the BNN sees
// it, so global and regional brightness changes (a lamp drifting or switched, a cloud, a camera's
// auto-exposure) do not turn the background into foreground. The image is cut into tiles of
// 2^tileShift pixels a side; each tile's correction (model / sensor, of HG_SEGMENT_GAIN_ONE per
// channel) is the ratio of the sensor's values to the model's strongest patterns over the tile's
// confidently background pixels whose brightness ratio lies within a bin of the tile's median
// ratio (robust to a person entering: up to half of the samples may be anything). Tiles with too
// few such pixels, or whose samples do not agree (fewer than three quarters near the median),
// keep their last correction.
#define HG_SEGMENT_GAIN_BINS 24u
#define HG_SEGMENT_GAIN_ONE 1024u
#define HG_SEGMENT_GAIN_MIN 128u   // corrections are clamped to [1/8, 8]
#define HG_SEGMENT_GAIN_MAX 8192u
#define HG_SEGMENT_GAIN_WORDS 8u   // per tile: correction R, G, B, samples used, median bin + 1 (0: none), 3 spare

// Light events: a frame in which the light changed at once over much of the view (a lamp switched,
// auto-exposure jumping). segment.event (one invocation) reads the tiles' median brightness
// ratios of the pixels that were background the frame before and writes, after the tiles
// (word tilesX * tilesY * HG_SEGMENT_GAIN_WORDS of the gain buffer), 1 where at least half of
// the tiles have a median and three quarters of those lie on the same side outside
// [2^-1/2, 2^1/2] (bins 11..14), then the counts of darker, brighter and estimated tiles. In an event frame segment.bnn
// re-learns each pixel that was background the frame before, outside the robot, and whose colour
// now is its strongest pattern's scaled (chromaticity within HG_SEGMENT_RELEARN_CHROMA / 256, or
// too dark to tell): the pattern takes the new colour and the pixel is background. A person in
// view the frame before is foreground in it and keeps his model.
#define HG_SEGMENT_EVENT_WORDS 4u
#define HG_SEGMENT_EVENT_NEAR_LO 11u
#define HG_SEGMENT_EVENT_NEAR_HI 14u
#define HG_SEGMENT_RELEARN_CHROMA 16u
#define HG_SEGMENT_RELEARN_DARK 30u  // inputs with channels summing below this skip the chromaticity test

// segment.gain: buffers 0 frame (as the sensor delivers it), 1 robot mask, 2 previous silhouette,
// 3 model (before this frame's update), 4 gains (read-write, HG_SEGMENT_GAIN_WORDS per tile,
// row-major). One invocation per tile.
// segment.compensate: buffers 0 frame, 1 gains, 2 compensated frame (out): each channel times the
// bilinearly interpolated correction of the four nearest tile centres. One invocation per group of
// four pixels.
// segment.event: buffer 0 the gain buffer (read-write). One invocation.
HG_STRUCT(SegmentGainParams) {
  hg_uint width;
  hg_uint height;
  hg_uint pixels;
  hg_uint groups;
  hg_uint patterns;
  hg_uint tileShift;  // tiles of 2^tileShift pixels a side (3..8)
  hg_uint tilesX;
  hg_uint tilesY;
  hg_uint firstFrame;   // 1: write unit corrections
  hg_uint hasMask;
  hg_uint hasPrevious;
  hg_uint weightMin;    // a pattern vouches for the background from this weight (of 65535) on
  hg_uint lumMin;       // and from this sum of its channels on (dark patterns carry no ratio)
  hg_uint clipMax;      // sensor and pattern channels at or above this are clipped: not sampled
  hg_uint countMin;     // samples a tile needs for a new correction
  hg_uint sampleShift;  // every 2^sampleShift-th pixel in x and y is sampled
};

#endif
