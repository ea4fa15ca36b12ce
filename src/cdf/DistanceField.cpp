#include "cdf_mppi/cdf/DistanceField.h"

#include <algorithm>

#include "cdf_mppi/Error.h"
#include "cdf_mppi/cdf/Recycled.h"

namespace cdf_mppi {

void FieldWorkspace::forget() {
  for (Remembered& r : remembered)
    r = Remembered();
  models.clear();
  queries = 0;
}

void FieldWorkspace::ModelSlots::clear() {
  for (auto& slot : slots_)
    slot.first = -1;
  next_ = 0;
}

const ContactSet::Matrix* FieldWorkspace::ModelSlots::find(int term, int slot) const {
  if (slot < 0 || slots_[static_cast<std::size_t>(slot)].first != term) return nullptr;
  return &slots_[static_cast<std::size_t>(slot)].second;
}

int FieldWorkspace::ModelSlots::store(int term, int slot, const ContactSet::Matrix& model) {
  if (slots_.empty()) return -1;
  if (find(term, slot) == nullptr) {
    slot = static_cast<int>(next_);
    next_ = (next_ + 1) % slots_.size();
  }
  auto& [owner, stored] = slots_[static_cast<std::size_t>(slot)];
  owner = term;
  stored = model;
  return slot;
}

FieldWorkspace DistanceField::makeWorkspace() const {
  FieldWorkspace ws(*this);
  ws.value.gradient.setZero(static_cast<Eigen::Index>(dof()));
  ws.candidate.gradient.setZero(static_cast<Eigen::Index>(dof()));
  ws.spareValues.assign(kValuesWithin, ws.candidate);
  prepare(ws);
  return ws;
}

void DistanceField::checkWorkspace(const FieldWorkspace& ws) const {
  if (!ws.madeBy(*this))
    throw Error(
        "DistanceField: a workspace made by another field (use this field's makeWorkspace)");
}

void DistanceField::nearest(const Eigen::VectorXd& q, FieldWorkspace& ws, FieldValue& out) const {
  checkWorkspace(ws);
  out.distance = std::numeric_limits<double>::infinity();
  out.obstacle = out.selfPair = out.link = -1;
  FieldValue& candidate = ws.candidate;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    evaluate(q, i, ws, candidate);
    if (candidate.distance < out.distance) std::swap(out, candidate);
  }
  if (out.obstacle < 0) out.gradient.setZero(q.size());
}

void DistanceField::within(const Eigen::VectorXd& q, double radius, FieldWorkspace& ws,
                           std::vector<FieldValue>& out) const {
  checkWorkspace(ws);
  recycle(out, ws.spareValues);
  FieldValue& value = ws.candidate;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    evaluate(q, i, ws, value);
    if (value.distance < radius) appendRecycled(out, ws.spareValues) = value;
  }
}

double DistanceField::collisionDepth(const Eigen::VectorXd& q, FieldWorkspace& ws,
                                     double* certified) const {
  nearest(q, ws, ws.value);
  const double depth = std::min(0.0, ws.value.distance);
  if (certified) *certified = depth < 0 ? 0.0 : std::max(0.0, certifiedDistance(q, ws));
  return depth;
}

FieldValue DistanceField::evaluate(const Eigen::VectorXd& q, std::size_t obstacle) const {
  FieldWorkspace ws = makeWorkspace();
  FieldValue value;
  evaluate(q, obstacle, ws, value);
  return value;
}

FieldValue DistanceField::nearest(const Eigen::VectorXd& q) const {
  FieldWorkspace ws = makeWorkspace();
  FieldValue value;
  nearest(q, ws, value);
  return value;
}

std::vector<FieldWorkspace> makeWorkspaces(const DistanceFields& fields) {
  std::vector<FieldWorkspace> workspaces;
  workspaces.reserve(fields.size());
  for (const auto& field : fields)
    workspaces.push_back(field->makeWorkspace());
  return workspaces;
}

}  // namespace cdf_mppi
