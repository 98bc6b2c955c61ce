#include "ros2_test_writer.h"

#include <sqlite3.h>

#include <stdexcept>

#include "ros1_test_writer.h"

namespace inspectmap::test {

namespace {

void Exec(sqlite3* db, const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK)
    throw std::runtime_error(std::string("sqlite3: ") + (err ? err : "?"));
}

}  // namespace

void WriteRos2TestBag(const std::filesystem::path& file, int n) {
  sqlite3* db = nullptr;
  if (sqlite3_open(file.c_str(), &db) != SQLITE_OK) throw std::runtime_error("sqlite3_open");
  Exec(db,
       "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
       "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
       "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp "
       "INTEGER NOT NULL, data BLOB NOT NULL);"
       "INSERT INTO topics VALUES(1, '/odom', 'nav_msgs/msg/Odometry', 'cdr', '');"
       "INSERT INTO topics VALUES(2, '/imu', 'sensor_msgs/msg/Imu', 'cdr', '');"
       "INSERT INTO topics VALUES(3, '/cam', 'sensor_msgs/msg/Image', 'cdr', '');");
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id, timestamp, data) VALUES(?,?,?)", -1, &st,
                         nullptr) != SQLITE_OK)
    throw std::runtime_error("sqlite3_prepare_v2");
  auto insert = [&](int topic, int64_t t, const std::vector<uint8_t>& data) {
    sqlite3_bind_int(st, 1, topic);
    sqlite3_bind_int64(st, 2, t);
    sqlite3_bind_blob(st, 3, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    if (sqlite3_step(st) != SQLITE_DONE) throw std::runtime_error("sqlite3_step");
    sqlite3_reset(st);
  };
  for (int i = n - 1; i >= 0; --i) {  // inserted backwards: the reader orders by time
    const test::TestPose p = TestPoseAt(i);
    CdrWriter od;
    od.Header(p.stamp_ns, "odom");
    od.String("base_link");
    for (double v : p.p) od.Put<double>(v);
    for (double v : p.q) od.Put<double>(v);
    for (int k = 0; k < 36; ++k) od.Put<double>(0);
    od.Put<double>(0.5), od.Put<double>(0), od.Put<double>(0);
    od.Put<double>(0), od.Put<double>(0), od.Put<double>(0.2);
    for (int k = 0; k < 36; ++k) od.Put<double>(0);
    insert(1, p.stamp_ns, od.bytes());

    CdrWriter imu;
    imu.Header(p.stamp_ns, "imu_link_x");  // 11 bytes: the doubles after it realign
    for (double v : {0.0, 0.0, 0.0, 1.0}) imu.Put<double>(v);
    for (int k = 0; k < 9; ++k) imu.Put<double>(0);
    imu.Put<double>(0.01 * i), imu.Put<double>(0), imu.Put<double>(0);
    for (int k = 0; k < 9; ++k) imu.Put<double>(0);
    imu.Put<double>(0), imu.Put<double>(0), imu.Put<double>(9.81);
    for (int k = 0; k < 9; ++k) imu.Put<double>(0);
    insert(2, p.stamp_ns, imu.bytes());

    CdrWriter im;
    im.Header(p.stamp_ns, "cam");
    im.Put<uint32_t>(2), im.Put<uint32_t>(3);
    im.String("mono8");
    im.Put<uint8_t>(0);
    im.Put<uint32_t>(3);
    im.Put<uint32_t>(6);
    for (int k = 0; k < 6; ++k) im.Put<uint8_t>(static_cast<uint8_t>(10 * i + k));
    insert(3, p.stamp_ns, im.bytes());
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
}

}  // namespace inspectmap::test
