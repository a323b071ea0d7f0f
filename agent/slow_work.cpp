#include "agent/slow_work.h"

#include <algorithm>
#include <exception>

#include <spdlog/spdlog.h>

namespace bc {

SlowWork::SlowWork(zmq::context_t& context, std::string wake_endpoint)
    : wake_endpoint_(std::move(wake_endpoint)), thread_([this, &context] { run(context); }) {}

SlowWork::~SlowWork() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    queue_.clear();
  }
  cv_.notify_all();
}

void SlowWork::post(std::string kind, Work work) {
  {
    std::lock_guard lock(mutex_);
    if (!kind.empty()) std::erase_if(queue_, [&](const auto& item) { return item.first == kind; });
    queue_.emplace_back(std::move(kind), std::move(work));
  }
  cv_.notify_all();
}

std::vector<SlowWork::Answer> SlowWork::take_answers() {
  std::lock_guard lock(mutex_);
  std::vector<Answer> out;
  out.swap(answers_);
  return out;
}

void SlowWork::run(zmq::context_t& context) {
  zmq::socket_t wake(context, zmq::socket_type::push);
  wake.set(zmq::sockopt::linger, 0);
  wake.connect(wake_endpoint_);
  for (;;) {
    Work work;
    {
      std::unique_lock lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      work = std::move(queue_.front().second);
      queue_.pop_front();
    }
    Answer answer;
    try {
      answer = work();  // the work answers its own failures; this is for the unforeseen
    } catch (const std::exception& e) {
      spdlog::error("agent: {}", e.what());
    }
    if (!answer) continue;
    {
      std::lock_guard lock(mutex_);
      answers_.push_back(std::move(answer));
    }
    wake.send(zmq::str_buffer("slow"), zmq::send_flags::dontwait);
  }
}

}  // namespace bc
