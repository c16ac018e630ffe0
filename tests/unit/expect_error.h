// EXPECT_ERROR(statement, Type, "text"): the statement throws Type and its
// message contains text. The type alone would pass a check that fails for
// the wrong reason; the message says which value was refused.
#pragma once

#include <gtest/gtest.h>

#include <string>

#define EXPECT_ERROR(statement, Type, text)                                                        \
  do {                                                                                             \
    try {                                                                                          \
      statement;                                                                                   \
      ADD_FAILURE() << #statement " did not throw";                                                \
    } catch (const Type& e) {                                                                      \
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << "message: " << e.what();  \
    }                                                                                              \
  } while (false)
