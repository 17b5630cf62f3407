// TripleBuffer, single-threaded: what the consumer sees after which producer calls.

#include "firmware/buffers/triple_buffer.hpp"

#include <gtest/gtest.h>

namespace pkc::firmware {
namespace {

TEST(TripleBuffer, ReaderSeesTheInitialValueUntilTheFirstPublish)
{
  TripleBuffer<int> buffer(7);
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.front(), 7);
  buffer.back() = 8;  // written but not published
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.front(), 7);
}

TEST(TripleBuffer, UpdateTakesOnlyTheLatestPublishedValue)
{
  TripleBuffer<int> buffer(0);
  buffer.write(1);
  buffer.write(2);
  buffer.write(3);
  EXPECT_TRUE(buffer.update());
  EXPECT_EQ(buffer.front(), 3);
  EXPECT_FALSE(buffer.update());
  EXPECT_EQ(buffer.front(), 3);
}

TEST(TripleBuffer, FrontStaysPutWhileTheProducerKeepsWriting)
{
  TripleBuffer<int> buffer(0);
  buffer.write(1);
  ASSERT_TRUE(buffer.update());
  const int* held = &buffer.front();
  for (int v = 2; v < 10; ++v) {
    buffer.write(v);
    EXPECT_EQ(*held, 1) << "the producer wrote into the consumer's slot at value " << v;
  }
  EXPECT_TRUE(buffer.update());
  EXPECT_EQ(buffer.front(), 9);
}

}  // namespace
}  // namespace pkc::firmware
