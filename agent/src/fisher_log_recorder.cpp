#include "fisherkit/agent/fisher_log_recorder.hpp"

#include <filesystem>
#include <stdexcept>

namespace fisherkit::agent {

FisherLogRecorder::FisherLogRecorder(const std::string& path, const Trainer& trainer,
                                     FisherLogSchedule schedule, std::int64_t resume_before_update)
    : schedule_(schedule) {
  if (schedule.every < 1) throw std::invalid_argument("--log-every must be >= 1");
  if (schedule.episodes < -1 || schedule.episodes == 0)
    throw std::invalid_argument("--log-episodes must be >= 1 (or -1 for all)");
  fisher::FisherLogHeader header;
  header.spec = trainer.network().spec();
  header.beta = trainer.config().fisher_beta;
  header.env = trainer.config().env;
  header.seed = trainer.config().seed;

  namespace fs = std::filesystem;
  const std::string old = path + ".before-resume";
  const bool carry = resume_before_update >= 0 && fs::exists(path);
  if (carry) fs::rename(path, old);
  writer_ = std::make_unique<fisher::FisherLogWriter>(path, header);
  if (carry) {
    {
      fisher::FisherLogReader reader(old);
      for (std::int64_t i = 0; i < reader.count(); ++i) {
        const fisher::Snapshot s = reader.read(i);
        if (s.update >= resume_before_update) break;
        writer_->append(s);
      }
    }
    fs::remove(old);
  }
}

FisherLogRecorder::~FisherLogRecorder() = default;

bool FisherLogRecorder::selects(std::int64_t update, std::int64_t episode) const {
  return update % schedule_.every == 0 && (schedule_.episodes < 0 || episode < schedule_.episodes);
}

void fill_snapshot(const UpdateView& v, fisher::Snapshot& s) {
  s.theta = v.theta;
  s.states = v.states;
  s.actions = v.actions;
  s.targets = v.targets;
  s.grad = v.grad;
  fisher::SolveRecord rec;
  rec.x = v.solve.x;
  rec.solver = std::string(v.stepper);
  rec.status = v.solve.status;
  rec.message = v.solve.message;
  rec.stats = v.solve.stats;
  rec.stats.residual_history.clear();
  s.solve = std::move(rec);
  s.damping = v.damping;
  s.learning_rate = v.learning_rate;
  s.update = v.update;
  s.episode = v.episode;
}

void FisherLogRecorder::operator()(const UpdateView& v) {
  if (!writer_ || !selects(v.update, v.episode)) return;
  fill_snapshot(v, scratch_);
  writer_->append(scratch_);
}

std::int64_t FisherLogRecorder::count() const {
  return writer_ ? writer_->count() : 0;
}

void FisherLogRecorder::close() {
  if (writer_) writer_->close();
}

}  // namespace fisherkit::agent
