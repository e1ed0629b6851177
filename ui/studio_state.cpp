#include "ui/studio_state.h"

namespace saae::ui {

const char* model_kind_name(ModelKind kind) {
  switch (kind) {
    case ModelKind::Seq2Seq: return "Seq2Seq";
    case ModelKind::Saae: return "SAAE";
    case ModelKind::ConditionalSaae: return "Conditional SAAE";
  }
  return "?";
}

const char* train_state_name(TrainState state) {
  switch (state) {
    case TrainState::Idle: return "idle";
    case TrainState::Running: return "training";
    case TrainState::Paused: return "paused";
    case TrainState::Finished: return "finished";
    case TrainState::Failed: return "failed";
  }
  return "?";
}

const char* compare_role_name(CompareRole role) {
  switch (role) {
    case CompareRole::Real: return "real";
    case CompareRole::Reconstruction: return "reconstruction";
    case CompareRole::Restyle: return "restyle";
    case CompareRole::Generated: return "generated";
  }
  return "?";
}

}  // namespace saae::ui
