#include "motion_sink.hpp"

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

namespace bonestream::tools {
namespace {

constexpr size_t kPiece = 1 << 20;

class BvhSink final : public MotionSink {
 public:
  BvhSink(OutputPlan* plan, std::string path) : plan_(plan), path_(std::move(path)) {}
  ~BvhSink() override {
    if (rows_) std::fclose(rows_);
  }

  Status Begin(const scene::Skeleton& skeleton, double frame_time, int decimals) override {
    writer_ = std::make_unique<scene::BvhWriter>(skeleton, decimals);
    frame_time_ = frame_time;
    begun_ = true;
    rows_ = std::tmpfile();
    if (!rows_) return MakeError(ErrorCode::kIo, path_ + ": cannot create a temporary file: " + std::strerror(errno));
    return Status::Ok();
  }
  Status Frame(const scene::Pose& pose) override {
    writer_->AppendFrame(pose, &buffer_);
    ++frames_;
    return buffer_.size() >= kPiece ? Spill() : Status::Ok();
  }
  Status End() override {
    if (!begun_) return MakeError(ErrorCode::kCorrupt, path_ + ": no frame was decoded");
    BS_RETURN_IF_ERROR(Spill());
    BS_RETURN_IF_ERROR(plan_->Write(path_, writer_->Header(frames_, frame_time_)));
    std::rewind(rows_);
    std::string piece(kPiece, '\0');
    for (;;) {
      const size_t n = std::fread(piece.data(), 1, piece.size(), rows_);
      if (n == 0) break;
      BS_RETURN_IF_ERROR(plan_->Append(path_, piece.data(), n));
    }
    if (std::ferror(rows_)) return MakeError(ErrorCode::kIo, path_ + ": temporary file read failed");
    return Status::Ok();
  }

 private:
  Status Spill() {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), rows_) != buffer_.size()) {
      return MakeError(ErrorCode::kIo, path_ + ": temporary file write failed: " + std::strerror(errno));
    }
    buffer_.clear();
    return Status::Ok();
  }

  OutputPlan* plan_;
  std::string path_;
  std::unique_ptr<scene::BvhWriter> writer_;
  std::FILE* rows_ = nullptr;
  std::string buffer_;
};

class JsonSink final : public MotionSink {
 public:
  JsonSink(OutputPlan* plan, std::string path) : plan_(plan), path_(std::move(path)) {}

  Status Begin(const scene::Skeleton& skeleton, double frame_time, int /*decimals*/) override {
    frame_time_ = frame_time;
    begun_ = true;
    nlohmann::json bones = nlohmann::json::array();
    for (const auto& b : skeleton.bones) bones.push_back({{"id", b.id}, {"name", b.name}, {"parent", b.parent}});
    scene::Motion timing;
    timing.frame_time = frame_time;
    // the object with an empty "frames" array (the last key), opened again for the frames
    std::string head = nlohmann::json{{"fps", timing.fps()}, {"bones", bones},
                                      {"components", "tx ty tz ra rb rc sx sy sz sox soy soz soa cx cy cz"},
                                      {"frames", nlohmann::json::array()}}
                           .dump();
    head.resize(head.size() - 2);  // "]}"
    return plan_->Write(path_, head);
  }
  Status Frame(const scene::Pose& pose) override {
    if (frames_ > 0) buffer_.push_back(',');
    nlohmann::json f = nlohmann::json::array();
    for (const auto& v : pose) f.push_back(v);
    buffer_ += f.dump();
    ++frames_;
    return buffer_.size() >= kPiece ? Flush() : Status::Ok();
  }
  Status End() override {
    if (!begun_) return MakeError(ErrorCode::kCorrupt, path_ + ": no frame was decoded");
    buffer_ += "]}\n";
    return Flush();
  }

 private:
  Status Flush() {
    const Status st = plan_->Append(path_, buffer_.data(), buffer_.size());
    buffer_.clear();
    return st;
  }
  OutputPlan* plan_;
  std::string path_;
  std::string buffer_;
};

}  // namespace

std::unique_ptr<MotionSink> MakeMotionSink(const std::string& format, OutputPlan* plan, const std::string& path) {
  if (format == "bvh") return std::make_unique<BvhSink>(plan, path);
  if (format == "json") return std::make_unique<JsonSink>(plan, path);
  return nullptr;
}

}  // namespace bonestream::tools
