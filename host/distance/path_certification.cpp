#include "host/distance/path_certification.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace hg {

std::vector<double> jointRadii(const RobotModel& robot) {
  const size_t n = robot.dof();
  std::vector<double> reach(n + 1, 0.0);  // link k's furthest vertex from frame k's origin
  for (size_t k = 1; k <= n && k < robot.links.size(); ++k)
    for (const auto& v : robot.links[k].vertices) reach[k] = std::max(reach[k], double(v.cast<double>().norm()));
  std::vector<double> r(n, 0.0);
  for (size_t j = 1; j <= n; ++j) {
    double chain = 0;  // |o_k - o_(j-1)| <= sum of the offsets from joint j to link k
    for (size_t k = j; k <= n; ++k) {
      const DhJoint& dh = robot.joints[k - 1];
      chain += std::hypot(dh.a, dh.d);
      if (k < robot.links.size() && !robot.links[k].vertices.empty()) r[j - 1] = std::max(r[j - 1], chain + reach[k]);
    }
  }
  return r;
}

double displacementBound(const std::vector<double>& radii, const std::vector<double>& qa,
                         const std::vector<double>& qb) {
  if (qa.size() != radii.size() || qb.size() != radii.size())
    throw InputError("displacement bound: poses of " + std::to_string(qa.size()) + " and " + std::to_string(qb.size()) +
                     " joints for a robot of " + std::to_string(radii.size()));
  double s = 0;
  for (size_t j = 0; j < radii.size(); ++j) s += std::abs(qb[j] - qa[j]) * radii[j];
  // Rounded up: the bound must not shrink below the true travel.
  return s * (1 + 1e-12) + 1e-12;
}

SegmentCertificate certifySegment(const std::vector<double>& qa, const std::vector<double>& qb,
                                  const std::vector<double>& radii,
                                  const std::function<double(const std::vector<double>&)>& distance,
                                  const CertifyOptions& opt) {
  SegmentCertificate c;
  struct Piece {
    std::vector<double> a, b;
    double da, db;
  };
  auto query = [&](const std::vector<double>& q) {
    ++c.queries;
    return distance(q);
  };
  const double da = query(qa), db = query(qb);
  for (const auto* q : {&qa, &qb}) {
    if ((q == &qa ? da : db) <= opt.margin) {
      c.verdict = SegmentCertificate::Verdict::Contact;
      c.contact = *q;
      return c;
    }
  }
  std::vector<Piece> stack{{qa, qb, da, db}};
  double clearance = std::numeric_limits<double>::infinity();
  while (!stack.empty()) {
    Piece p = std::move(stack.back());
    stack.pop_back();
    const double delta = displacementBound(radii, p.a, p.b);
    // Beyond the margin everywhere: a point reaching within it would cover more than d_a - m
    // from one end and d_b - m from the other.
    const double room = p.da + p.db - 2 * opt.margin;
    if (delta < room && delta <= opt.accept * room) {
      ++c.pieces;
      clearance = std::min({clearance, p.da, p.db, 0.5 * (p.da + p.db - delta)});
      continue;
    }
    double step = 0;
    for (size_t j = 0; j < p.a.size(); ++j) step = std::max(step, std::abs(p.b[j] - p.a[j]));
    if (step < opt.minStep || c.queries >= opt.maxQueries) {
      c.verdict = SegmentCertificate::Verdict::Unresolved;
      return c;
    }
    std::vector<double> mid(p.a.size());
    for (size_t j = 0; j < mid.size(); ++j) mid[j] = 0.5 * (p.a[j] + p.b[j]);
    const double dm = query(mid);
    if (dm <= opt.margin) {
      c.verdict = SegmentCertificate::Verdict::Contact;
      c.contact = mid;
      return c;
    }
    // The piece nearer q_a is certified first, so a contact is found nearest the start.
    stack.push_back({mid, std::move(p.b), dm, p.db});
    stack.push_back({std::move(p.a), std::move(mid), p.da, dm});
  }
  c.verdict = SegmentCertificate::Verdict::Free;
  c.clearance = clearance;
  c.speed = speedFactor(clearance, opt.lambda);
  return c;
}

}  // namespace hg
