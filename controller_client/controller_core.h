// The controller process's computation, free of any transport: raw counts in,
// SI commands out. The client loop and the in-process mode both call it; the
// control law itself is chosen by the controller file's type.
#pragma once

#include "common/reference.h"
#include "common/user_code.h"
#include "controller_client/bearing_control.h"
#include "controller_client/control_law.h"
#include "controller_client/lqg_control.h"
#include "controller_client/mimo_lead_lag.h"
#include "controller_client/stage_control.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace hilnet {

// A law of the user's own (type plugin or python, docs/extending.md).
// plugin: the shared library; python: the module file, and its class.
struct UserLawSettings : UserCodeSource {
  std::string class_name;  // python: the class in the module
};

struct ControllerSettings {
  std::string name = "leadlag_3_12";
  // A kind of controller_client/law_registry.cc: lead_lag | feedback_linearization
  // | sliding (bearing); mimo_lead_lag | lqg (stepper); stage_lqr_lqg; plugin | python.
  std::string type = "lead_lag";
  std::string file;                  // where it came from, for messages
  double sample_rate_hz = 5000.0;    // the rate the design is for
  BearingControlSettings bearing;    // lead_lag, feedback_linearization, sliding
  MimoLeadLagParams mimo;            // mimo_lead_lag
  LqgParams lqg;                     // lqg
  StageControlParams stage;          // stage_lqr_lqg
  UserLawSettings user;              // plugin, python
  ReferenceSettings reference;
  uint32_t controller_id = 1;
};

class ControllerCore {
 public:
  // Not real-time safe: designs the law, checks that it fits the plant's
  // descriptor and throws std::invalid_argument naming the mismatch.
  ControllerCore(const ControllerSettings& settings, const PlantDescriptor& plant);

  // Real-time safe: one controller step answering m.
  void step(const Measurement& m, Command& out) noexcept {
    law_->step(m, out);
    out.seq = m.seq;
    out.controller_id = controller_id_;
  }
  // Real-time safe: take over bumplessly from what the plant applies now (from
  // rest when no controller has commanded the plant yet).
  void initialize_bumpless(const Measurement& m) noexcept { law_->initialize_bumpless(m); }
  bool initializes_from_applied() const noexcept { return law_->initializes_from_applied(); }
  // Real-time safe: another controller is in control; follow what it applies.
  void track_applied(const Measurement& m) noexcept { law_->track_applied(m); }
  bool conditions_on_applied() const noexcept { return law_->conditions_on_applied(); }
  // Real-time safe: take over the state of `previous` (live tuning); false
  // when the laws differ in kind.
  bool continue_from(const ControllerCore& previous) noexcept { return law_->continue_from(*previous.law_); }
  uint32_t controller_id() const noexcept { return controller_id_; }
  const std::string& failure() const noexcept { return law_->failure(); }

 private:
  std::unique_ptr<ControlLaw> law_;
  uint32_t controller_id_;
};

}  // namespace hilnet
