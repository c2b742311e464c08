#include <visp_active/internal/ExclusiveUse.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace visp_active
{
namespace
{
struct Slot {
  const void *object = nullptr;
  std::thread::id owner;
  unsigned int depth = 0; // the same thread may take an object again (nested runs)
};

std::mutex &tableMutex()
{
  static std::mutex m;
  return m;
}

Slot *table()
{
  static Slot slots[ExclusiveUse::kSlots];
  return slots;
}

unsigned int &used() // slots past this one have never been taken: the scans stop there
{
  static unsigned int high = 0;
  return high;
}

Slot *find(const void *object)
{
  Slot *slots = table();
  for (unsigned int i = 0; i < used(); ++i)
    if (slots[i].object == object)
      return &slots[i];
  if (object == nullptr && used() < ExclusiveUse::kSlots)
    return &slots[used()++];
  return nullptr;
}
} // namespace

ExclusiveUse::ExclusiveUse(std::initializer_list<const void *> objects, const char *what)
{
  if (objects.size() > kMaxObjects)
    throw std::logic_error("ExclusiveUse: at most 16 objects at once");
  const std::lock_guard<std::mutex> lock(tableMutex());
  const std::thread::id me = std::this_thread::get_id();
  for (const void *object : objects) {
    if (!object)
      continue;
    const Slot *held = find(object);
    if (held && held->owner != me)
      throw std::runtime_error(std::string(what) +
                               " is being used by another thread: one thread at a time per simulation, its servo, "
                               "its sensor and its robot");
  }
  for (const void *object : objects) {
    if (!object)
      continue;
    Slot *slot = find(object);
    if (!slot)
      slot = find(nullptr);
    if (!slot) {
      for (unsigned int i = 0; i < m_count; ++i) // give back what this one took
        if (Slot *taken = find(m_objects[i]); taken && --taken->depth == 0)
          taken->object = nullptr;
      throw std::runtime_error(std::string(what) + ": more than 4096 objects in use at once");
    }
    slot->object = object;
    slot->owner = me;
    ++slot->depth;
    m_objects[m_count++] = object;
  }
}

ExclusiveUse::~ExclusiveUse()
{
  const std::lock_guard<std::mutex> lock(tableMutex());
  for (unsigned int i = 0; i < m_count; ++i)
    if (Slot *slot = find(m_objects[i]); slot && --slot->depth == 0)
      slot->object = nullptr;
}

bool ExclusiveUse::inUseElsewhere(const void *object)
{
  const std::lock_guard<std::mutex> lock(tableMutex());
  const Slot *slot = find(object);
  return slot && slot->owner != std::this_thread::get_id();
}
} // namespace visp_active
