// The mission lifecycle and the role names of store.h.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <utility>

#include "storage/store.h"

namespace furrow::storage {
namespace {

using S = MissionStatus;
constexpr S kAll[] = {S::kPlanned,   S::kDispatched, S::kAccepted, S::kRunning,
                      S::kCompleted, S::kAborted,    S::kCancelled};

TEST(Lifecycle, NamesRoundTrip) {
  std::set<std::string> names;
  for (S status : kAll) {
    names.insert(MissionStatusName(status));
    EXPECT_EQ(ParseMissionStatus(MissionStatusName(status)), status);
  }
  EXPECT_EQ(names, (std::set<std::string>{"planned", "dispatched", "accepted", "running",
                                          "completed", "aborted", "cancelled"}));
  EXPECT_EQ(ParseMissionStatus("Planned"), std::nullopt);
  EXPECT_EQ(ParseMissionStatus(""), std::nullopt);
}

TEST(Lifecycle, ActiveMeansARobotIsOnIt) {
  for (S status : kAll) {
    EXPECT_EQ(IsActive(status),
              status == S::kDispatched || status == S::kAccepted || status == S::kRunning)
        << MissionStatusName(status);
  }
}

TEST(Lifecycle, TransitionTableIsTheDocumentedOne) {
  const std::set<std::pair<S, S>> allowed = {
      {S::kPlanned, S::kDispatched},   {S::kPlanned, S::kCancelled},
      {S::kDispatched, S::kAccepted},  {S::kDispatched, S::kAborted},
      {S::kDispatched, S::kCancelled}, {S::kAccepted, S::kRunning},
      {S::kAccepted, S::kAborted},     {S::kAccepted, S::kCancelled},
      {S::kRunning, S::kCompleted},    {S::kRunning, S::kAborted},
      {S::kRunning, S::kCancelled},    {S::kAborted, S::kDispatched},
      {S::kCancelled, S::kDispatched},
  };
  for (S from : kAll) {
    for (S to : kAll) {
      const bool expected = from == to || allowed.count({from, to}) > 0;
      EXPECT_EQ(IsAllowedTransition(from, to), expected)
          << MissionStatusName(from) << " -> " << MissionStatusName(to);
    }
  }
}

TEST(Roles, NamesRoundTrip) {
  EXPECT_STREQ(RoleName(Role::kViewer), "viewer");
  EXPECT_STREQ(RoleName(Role::kOperator), "operator");
  EXPECT_STREQ(RoleName(Role::kAdmin), "admin");
  for (Role role : {Role::kViewer, Role::kOperator, Role::kAdmin}) {
    EXPECT_EQ(ParseRole(RoleName(role)), role);
  }
  EXPECT_EQ(ParseRole("root"), std::nullopt);
  EXPECT_LT(Role::kViewer, Role::kOperator);
  EXPECT_LT(Role::kOperator, Role::kAdmin);
}

TEST(Clock, SystemClockIsUnixMilliseconds) {
  const int64_t now = SystemUnixMsClock()();
  EXPECT_GT(now, 1600000000000);  // after 2020
  EXPECT_LT(now, 4102444800000);  // before 2100
}

}  // namespace
}  // namespace furrow::storage
