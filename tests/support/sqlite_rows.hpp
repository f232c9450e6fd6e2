#pragma once
// Reading a bag's sqlite3 database the way rosbag2 does, for the record tests:
// a query's rows as text (NULL as "NULL"), so tables compare with ==.
// Header only: only the tests that read bags (and link SQLite) include it.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <string>
#include <vector>

namespace swarmsight::testing {

/// Runs `sql` and returns its rows; a query that does not compile fails the test.
inline std::vector<std::vector<std::string>> sqlite_rows(sqlite3* db, const std::string& sql) {
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql << ": " << sqlite3_errmsg(db);
  std::vector<std::vector<std::string>> rows;
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    std::vector<std::string> r;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const auto* p = sqlite3_column_text(st, c);
      r.push_back(p ? reinterpret_cast<const char*>(p) : "NULL");
    }
    rows.push_back(r);
  }
  sqlite3_finalize(st);
  return rows;
}

}  // namespace swarmsight::testing
