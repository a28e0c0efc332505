// The quadtree family's per-word logic, written once in the common subset of C++, OpenCL C and
// GLSL (common/hg_port.h): the GPU kernels' whole invocations, and the parent-word arithmetic the
// CPU reference shares with them. The reference keeps its own plain level-0 packing (a loop over
// the 32 pixels) as the specification the byte tricks below are checked against.
#ifndef HG_QUADTREE_CORE_H
#define HG_QUADTREE_CORE_H
#include "common/hg_port.h"
#include "quadtree/quadtree_params.h"

HG_CORE_BEGIN

// The three planes of one pyramid word.
HG_STRUCT(QtWord3) {
  hg_uint any;
  hg_uint all;
  hg_uint chg;
};

// Gathers the even bits of x into the low 16 bits.
HG_FN hg_uint qtEvenBits(hg_uint x) {
  x &= 0x55555555u;
  x = (x | (x >> 1u)) & 0x33333333u;
  x = (x | (x >> 2u)) & 0x0f0f0f0fu;
  x = (x | (x >> 4u)) & 0x00ff00ffu;
  x = (x | (x >> 8u)) & 0x0000ffffu;
  return x;
}

// One parent word from its 2x2 child words (rows r0, r1; lo covers parent nodes 0..15, hi
// 16..31): `all` combines with AND, `any` and `chg` with OR, vertically, then in horizontal
// pairs that land on even bits.
HG_FN hg_uint qtParentWord(hg_uint r0lo, hg_uint r0hi, hg_uint r1lo, hg_uint r1hi, bool isAll) {
  hg_uint lo = isAll ? (r0lo & r1lo) : (r0lo | r1lo);
  hg_uint hi = isAll ? (r0hi & r1hi) : (r0hi | r1hi);
  lo = isAll ? (lo & (lo >> 1u)) : (lo | (lo >> 1u));
  hi = isAll ? (hi & (hi >> 1u)) : (hi | (hi >> 1u));
  return qtEvenBits(lo) | (qtEvenBits(hi) << 16u);
}

HG_FN QtWord3 qtParentWord3(QtWord3 a, QtWord3 b, QtWord3 c, QtWord3 d) {
  QtWord3 r;
  r.any = qtParentWord(a.any, b.any, c.any, d.any, false);
  r.all = qtParentWord(a.all, b.all, c.all, d.all, true);
  r.chg = qtParentWord(a.chg, b.chg, c.chg, d.chg, false);
  return r;
}

HG_FN QtWord3 qtNeutral() {
  QtWord3 r;
  r.any = 0u;
  r.all = 0xffffffffu;
  r.chg = 0u;
  return r;
}

// Stores a word's three planes into `buffer` (a macro: GLSL cannot pass a buffer to a function).
#define HG_QT_STORE(buffer, word, plane, w) \
  do {                                      \
    const hg_uint qtAt_ = (word);           \
    const hg_uint qtPlane_ = (plane);       \
    const QtWord3 qtW_ = (w);               \
    buffer[qtAt_] = qtW_.any;               \
    buffer[qtAt_ + qtPlane_] = qtW_.all;    \
    buffer[qtAt_ + 2u * qtPlane_] = qtW_.chg; \
  } while (false)

// One bit per non-zero byte of w, in byte order: the high bit of each byte after adding 0x7f
// to its low seven bits, gathered to bits 21..24 by a carry-free multiply.
HG_FN hg_uint qtNonZeroBytes(hg_uint w) {
  const hg_uint t = ((((w & 0x7f7f7f7fu) + 0x7f7f7f7fu) | w) & 0x80808080u) >> 7u;
  return ((t * 0x00204081u) >> 21u) & 0xfu;
}

#if !defined(HG_GLSL) || defined(KERNEL_BASE)
// Level-0 word (wx, y) of quadtree.base as (any, all, chg), stored; the neutral value outside
// the level. The mask is read a word (4 pixels) at a time.
HG_FN QtWord3 qtLevel0Word(HG_PARAM(const hg_uint* maskWords) HG_PARAM(const hg_uint* prevWords)
                               HG_PARAM(hg_uint* outWords) QuadtreeBaseParams p, hg_uint wx, hg_uint y) {
  if (wx >= p.pitch || y >= p.height) return qtNeutral();
  const hg_uint x0 = wx * 32u;
  const hg_uint n = p.width - x0 < 32u ? p.width - x0 : 32u;
  // The 32 bytes start anywhere in a word (odd widths); funnel-shift pairs of words into place.
  // Bytes past the row are masked off below; reads past the mask's last word return 0.
  const hg_uint first = y * p.width + x0;
  const hg_uint lastWord = (p.width * p.height - 1u) >> 2u;
  const hg_uint w0 = first >> 2u;
  const hg_uint shift = (first & 3u) * 8u;
  hg_uint setBits = 0u;
  hg_uint cur = maskWords[w0];
  for (hg_uint k = 0u; k < 8u; ++k) {
    const hg_uint next = w0 + k + 1u <= lastWord ? maskWords[w0 + k + 1u] : 0u;
    const hg_uint w = shift == 0u ? cur : ((cur >> shift) | (next << (32u - shift)));
    setBits |= qtNonZeroBytes(w) << (4u * k);
    cur = next;
  }
  const hg_uint valid = n == 32u ? 0xffffffffu : ((1u << n) - 1u);
  setBits &= valid;
  const hg_uint word = y * p.pitch + wx;
  QtWord3 r;
  r.any = setBits;
  r.all = setBits | ~valid;
  r.chg = p.hasPrevious != 0u ? (setBits ^ prevWords[word]) : valid;
  HG_QT_STORE(outWords, word, p.plane, r);
  return r;
}

// Invocation (wx, y) of quadtree.base: level-0 words (2wx..2wx+1, 2y..2y+1) and level-1 word
// (wx, y) when level 1 exists.
HG_FN void qtBase(HG_PARAM(const hg_uint* maskWords) HG_PARAM(const hg_uint* prevWords) HG_PARAM(hg_uint* outWords)
                      QuadtreeBaseParams p, hg_uint wx, hg_uint y) {
  if (2u * wx >= p.pitch || 2u * y >= p.height) return;
  const QtWord3 a = qtLevel0Word(HG_ARG(maskWords) HG_ARG(prevWords) HG_ARG(outWords) p, 2u * wx, 2u * y);
  const QtWord3 b = qtLevel0Word(HG_ARG(maskWords) HG_ARG(prevWords) HG_ARG(outWords) p, 2u * wx + 1u, 2u * y);
  const QtWord3 c = qtLevel0Word(HG_ARG(maskWords) HG_ARG(prevWords) HG_ARG(outWords) p, 2u * wx, 2u * y + 1u);
  const QtWord3 d = qtLevel0Word(HG_ARG(maskWords) HG_ARG(prevWords) HG_ARG(outWords) p, 2u * wx + 1u, 2u * y + 1u);
  if (p.level1Pitch == 0u) return;
  HG_QT_STORE(outWords, p.level1Offset + y * p.level1Pitch + wx, p.level1Pitch * p.level1Height,
              qtParentWord3(a, b, c, d));
}

#endif

#if !defined(HG_GLSL) || defined(KERNEL_REDUCE)
// Word (wx, y) of the reduce's source level, or the neutral value outside it.
HG_FN QtWord3 qtSrcWord(HG_PARAM(hg_uint* pyr) QuadtreeReduceParams p, hg_uint wx, hg_uint y) {
  if (wx >= p.srcPitch || y >= p.srcHeight) return qtNeutral();
  const hg_uint i = p.srcOffset + y * p.srcPitch + wx;
  QtWord3 r;
  r.any = pyr[i];
  r.all = pyr[i + p.srcPlane];
  r.chg = pyr[i + 2u * p.srcPlane];
  return r;
}

// Invocation (wx, y) of quadtree.reduce: destination word (wx, y) from the level below.
HG_FN void qtReduce(HG_PARAM(hg_uint* pyr) QuadtreeReduceParams p, hg_uint wx, hg_uint y) {
  if (wx >= p.dstPitch || y >= p.dstHeight) return;
  HG_QT_STORE(pyr, p.dstOffset + y * p.dstPitch + wx, p.dstPlane,
              qtParentWord3(qtSrcWord(HG_ARG(pyr) p, 2u * wx, 2u * y), qtSrcWord(HG_ARG(pyr) p, 2u * wx + 1u, 2u * y),
                            qtSrcWord(HG_ARG(pyr) p, 2u * wx, 2u * y + 1u),
                            qtSrcWord(HG_ARG(pyr) p, 2u * wx + 1u, 2u * y + 1u)));
}

#endif

HG_CORE_END

#endif
