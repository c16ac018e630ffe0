#include "controller_client/user_law_adapter.h"

#include <cmath>
#include <filesystem>

namespace hilnet {

namespace {

constexpr std::size_t kStageAxes = 6;  // x, y, phi, z, theta, psi

std::vector<UserChannel> channels(const std::vector<ChannelDescriptor>& from) {
  std::vector<UserChannel> out;
  for (const auto& c : from) out.push_back({c.name, c.unit, c.min_value, c.max_value, c.operating_value});
  return out;
}

}  // namespace

UserLawContext user_law_context(const PlantDescriptor& plant, const ReferenceSettings& reference) {
  UserLawContext c;
  c.plant = plant.plant;
  c.sample_rate_hz = plant.sample_rate_hz;
  c.measurements = channels(plant.measurements);
  c.commands = channels(plant.commands);
  c.references = reference.kind == ReferenceSettings::Kind::kAxisSteps ? kStageAxes : 1;
  return c;
}

UserLawAdapter::UserLawAdapter(std::unique_ptr<UserLaw> law, const ReferenceSettings& reference, const PlantDescriptor& plant)
    : law_(std::move(law)), reference_(reference), scaling_(plant), references_(user_law_context(plant, reference).references) {
  if (scaling_.measurements > kMaxChannels || scaling_.commands > kMaxChannels) {
    throw std::invalid_argument("controller does not fit the plant: more than " + std::to_string(kMaxChannels) + " channels");
  }
  for (const auto& c : plant.commands) command_names_.push_back(c.name);
}

const UserLawSample& UserLawAdapter::sample(const Measurement& m) noexcept {
  const double t_s = static_cast<double>(m.t_sample_ns) * 1e-9;
  for (std::size_t j = 0; j < scaling_.measurements; ++j) y_[j] = scaling_.si(m, j);
  if (references_ == 1) {
    r_[0] = reference_at(reference_, t_s);
  } else {
    for (std::size_t a = 0; a < references_; ++a) r_[a] = axis_reference(reference_, static_cast<int>(a), t_s);
  }
  const std::size_t applied = m.applied_seq == kNoSeq ? 0 : std::min<std::size_t>(m.applied_count, scaling_.commands);
  for (std::size_t j = 0; j < applied; ++j) applied_[j] = m.applied[j];
  sample_.seq = m.seq;
  sample_.t_s = t_s;
  sample_.measurements = {y_.data(), scaling_.measurements};
  sample_.reference = {r_.data(), references_};
  sample_.applied = {applied_.data(), applied};
  return sample_;
}

void UserLawAdapter::step(const Measurement& m, Command& out) noexcept {
  if (!failure_.empty()) return;
  const UserLawSample& s = sample(m);
  try {
    law_->step(s, {u_.data(), scaling_.commands});
  } catch (const std::exception& e) {
    failure_ = e.what();
    return;
  } catch (...) {
    failure_ = "step threw something that is not a std::exception";
    return;
  }
  for (std::size_t j = 0; j < scaling_.commands; ++j) {
    if (!std::isfinite(u_[j])) {
      failure_ = "step returned " + std::to_string(u_[j]) + " for command '" + command_names_[j] + "'";
      return;
    }
    out.values[j] = scaling_.clamp(j, u_[j]);
  }
  out.count = static_cast<uint32_t>(scaling_.commands);
  out.reference_count = static_cast<uint32_t>(references_);
  for (std::size_t a = 0; a < references_; ++a) out.reference[a] = r_[a];
}

void UserLawAdapter::initialize_bumpless(const Measurement& m) noexcept {
  if (!failure_.empty()) return;
  try {
    law_->reset(sample(m));
  } catch (const std::exception& e) {
    failure_ = e.what();
  } catch (...) {
    failure_ = "reset threw something that is not a std::exception";
  }
}

bool UserLawAdapter::continue_from(const ControlLaw& previous) noexcept {
  const auto* old = dynamic_cast<const UserLawAdapter*>(&previous);
  if (old == nullptr || !failure_.empty()) return false;
  try {
    return law_->continue_from(*old->law_);
  } catch (const std::exception& e) {
    failure_ = e.what();
  } catch (...) {
    failure_ = "continue_from threw something that is not a std::exception";
  }
  return false;
}

}  // namespace hilnet
