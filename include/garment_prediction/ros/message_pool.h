#pragma once
// Messages published by pointer: a subscriber in the same process (nodelets in one manager) gets the pointer, not a
// copy, so a published message must not change while anyone holds it. The pool hands out a message nobody holds
// (its use count is the pool's alone) or a new one: in a steady stream it cycles through a few, allocating nothing.

#include <vector>

#include <boost/make_shared.hpp>
#include <boost/shared_ptr.hpp>

namespace gp_ros {

template <class Message>
class MessagePool {
 public:
  /// A message to fill and publish; it keeps its buffers from its last use, so equal sizes allocate nothing.
  boost::shared_ptr<Message> next() {
    for (const boost::shared_ptr<Message>& m : messages_) {
      if (m.use_count() == 1) return m;
    }
    messages_.push_back(boost::make_shared<Message>());
    return messages_.back();
  }

  /// Messages made so far (those still held by subscribers, and the free ones).
  size_t size() const { return messages_.size(); }

 private:
  std::vector<boost::shared_ptr<Message>> messages_;
};

}  // namespace gp_ros
