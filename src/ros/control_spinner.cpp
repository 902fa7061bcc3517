#include "rl2/ros/control_spinner.h"

#include <pthread.h>
#include <ros/ros.h>
#include <sched.h>

#include <cstring>
#include <stdexcept>

namespace rl2 {
namespace ros_glue {

ControlSpinner::ControlSpinner(ros::CallbackQueue* queue, int threads, const std::string& name, int realtime_priority)
    : queue_(queue), name_(name.substr(0, 15)), wanted_(realtime_priority), granted_(realtime_priority) {
  if (realtime_priority < 0 || realtime_priority > 99) {
    throw std::invalid_argument(name + ": realtime_priority must be 0 (normal scheduling) .. 99, got " +
                                std::to_string(realtime_priority));
  }
  if (threads < 1 || !queue) throw std::invalid_argument(name + ": a control spinner needs a queue and >= 1 thread");
  for (int i = 0; i < threads; ++i) threads_.emplace_back(&ControlSpinner::run, this, i);
  while (started_ < threads) std::this_thread::yield();  // priority() is then the threads'
}

std::string ControlSpinner::describe() const {
  return priority() > 0 ? "SCHED_FIFO " + std::to_string(priority()) : "normal priority";
}

ControlSpinner::~ControlSpinner() {
  stop_ = true;
  for (auto& t : threads_) t.join();
}

void ControlSpinner::run(int) {
  pthread_setname_np(pthread_self(), name_.c_str());
  if (wanted_ > 0) {
    sched_param p{};
    p.sched_priority = wanted_;
    const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
    if (err != 0) {
      granted_ = 0;
      if (!warned_.exchange(true)) {
        ROS_WARN("%s: cannot run at real-time priority %d (%s): it needs CAP_SYS_NICE or an rtprio limit "
                 "(ulimit -r, /etc/security/limits.conf); running at normal priority (realtime_priority:=0 "
                 "silences this)", name_.c_str(), wanted_, std::strerror(err));
      }
    }
  }
  ++started_;
  while (!stop_ && ros::ok()) queue_->callAvailable(ros::WallDuration(0.1));
}

}  // namespace ros_glue
}  // namespace rl2
