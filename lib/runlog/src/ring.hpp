#pragma once
// Internal: the preallocated single-producer/single-consumer ring of one table. The producer
// (push) and the consumer (the writer thread, or close/flush holding the writer's I/O lock) each
// own one index; slots hold a row's numeric values and its texts (NUL-padded, fixed stride).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <span>
#include <string_view>
#include <vector>

namespace drivecal::runlog::detail {

// Length of the longest prefix of `text` of at most `max_bytes` bytes that does not cut a UTF-8
// character.
inline std::size_t utf8_prefix(std::string_view text, std::size_t max_bytes) noexcept {
  if (text.size() <= max_bytes) return text.size();
  std::size_t n = max_bytes;
  while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0U) == 0x80U) --n;
  return n;
}

class Ring {
 public:
  Ring(std::size_t capacity, std::size_t values, const std::vector<std::size_t>& text_bytes)
      : capacity_(capacity), values_(values), text_bytes_(text_bytes) {
    text_offsets_.reserve(text_bytes_.size());
    for (const std::size_t bytes : text_bytes_) {
      text_offsets_.push_back(text_stride_);
      text_stride_ += bytes + 1;  // NUL
    }
    numbers_.assign(capacity_ * values_, 0.0);
    texts_.assign(capacity_ * text_stride_, '\0');
  }

  std::size_t capacity() const noexcept { return capacity_; }
  std::size_t values() const noexcept { return values_; }
  std::size_t texts() const noexcept { return text_bytes_.size(); }
  std::size_t text_bytes(std::size_t k) const noexcept { return text_bytes_[k]; }

  // Producer side. False if full.
  bool push(std::span<const double> row, std::span<const std::string_view> texts) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= capacity_) return false;
    const std::size_t slot = static_cast<std::size_t>(head % capacity_);
    if (values_ > 0) std::memcpy(&numbers_[slot * values_], row.data(), values_ * sizeof(double));
    for (std::size_t k = 0; k < text_bytes_.size(); ++k) {
      char* out = &texts_[slot * text_stride_ + text_offsets_[k]];
      const std::size_t n = utf8_prefix(texts[k], text_bytes_[k]);
      if (n > 0) std::memcpy(out, texts[k].data(), n);
      std::memset(out + n, 0, text_bytes_[k] + 1 - n);
    }
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side: rows [tail, head) may be read, then released.
  std::uint64_t readable_end() const noexcept { return head_.load(std::memory_order_acquire); }
  std::uint64_t tail() const noexcept { return tail_.load(std::memory_order_relaxed); }
  const double* row(std::uint64_t sequence) const noexcept {
    return numbers_.data() + static_cast<std::size_t>(sequence % capacity_) * values_;
  }
  const char* text(std::uint64_t sequence, std::size_t k) const noexcept {
    return texts_.data() + static_cast<std::size_t>(sequence % capacity_) * text_stride_ +
           text_offsets_[k];
  }
  void release_until(std::uint64_t sequence) noexcept {
    tail_.store(sequence, std::memory_order_release);
  }

 private:
  std::size_t capacity_;
  std::size_t values_;
  std::vector<std::size_t> text_bytes_;
  std::vector<std::size_t> text_offsets_;
  std::size_t text_stride_ = 0;
  std::vector<double> numbers_;
  std::vector<char> texts_;
  alignas(64) std::atomic<std::uint64_t> head_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
};

}  // namespace drivecal::runlog::detail
