// railtwin-cyclone-reader: subscribes one public railtwin topic with Eclipse Cyclone DDS (C types
// generated from idl/railtwin.idl by Cyclone's idlc) and prints every sample as one JSON line,
// field names and order as railtwin-monitor --format json prints them (docs/topics.md). Doubles
// are printed with 17 significant digits in exponent form: parsed back they are the same bits.
//
//   railtwin-cyclone-reader --domain D --topic adhesion_estimate|heartbeat|vehicle_state
//                           [--count N] [--timeout S] [--volatile]
//
// QoS as docs/topics.md states for the topic: RELIABLE, TRANSIENT_LOCAL for the latched topics
// (adhesion estimates, heartbeats; --volatile to ask for VOLATILE instead), KEEP_ALL on the
// reader so that nothing is dropped on this side. Discovery is Cyclone's default (SIMPLE,
// multicast on the loopback or the configured interface). Exit 0 when --count samples arrived
// or at the timeout / SIGTERM without --count, 4 when --count was not reached by --timeout,
// 2 on bad usage, 3 when DDS fails.
#include <inttypes.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "railtwin.h"

static volatile sig_atomic_t stop_requested = 0;
static void OnSignal(int sig) {
  (void)sig;
  stop_requested = 1;
}

static void PrintDouble(const char* name, double v, int first) {
  printf("%s\"%s\":%.16e", first ? "" : ",", name, v);
}
static void PrintUint(const char* name, uint64_t v, int first) {
  printf("%s\"%s\":%" PRIu64, first ? "" : ",", name, v);
}
static void PrintInt(const char* name, int64_t v, int first) {
  printf("%s\"%s\":%" PRId64, first ? "" : ",", name, v);
}
static void PrintString(const char* name, const char* v, int first) {
  printf("%s\"%s\":\"", first ? "" : ",", name);
  for (const char* c = v ? v : ""; *c != '\0'; ++c) {
    const unsigned char u = (unsigned char)*c;
    if (u == '"' || u == '\\') {
      printf("\\%c", u);
    } else if (u < 0x20) {
      printf("\\u%04x", u);
    } else {
      putchar(u);
    }
  }
  putchar('"');
}
static void PrintEnum(const char* name, const char* const* names, size_t count, int v, int first) {
  const char* text = (v >= 0 && (size_t)v < count) ? names[v] : "?";
  PrintString(name, text, first);
}

static const char* const kRailCondition[] = {"RAIL_UNKNOWN", "RAIL_DRY", "RAIL_WET",
                                             "RAIL_LOW_ADHESION", "RAIL_VERY_LOW_ADHESION"};
static const char* const kEstimatorHealth[] = {"ESTIMATOR_INITIALISING", "ESTIMATOR_OK",
                                               "ESTIMATOR_DEGRADED", "ESTIMATOR_NOT_OBSERVABLE",
                                               "ESTIMATOR_FAILED"};
static const char* const kServiceState[] = {"SERVICE_STARTING", "SERVICE_RUNNING",
                                            "SERVICE_DEGRADED", "SERVICE_STOPPING",
                                            "SERVICE_FAILED"};
static const char* const kTravelDirection[] = {"TRAVEL_UNKNOWN", "TRAVEL_INCREASING",
                                               "TRAVEL_DECREASING"};
static const char* const kPositionSource[] = {"POSITION_NONE", "POSITION_MEASURED",
                                              "POSITION_DEAD_RECKONED"};
#define COUNT_OF(a) (sizeof(a) / sizeof((a)[0]))

static void PrintEstimate(const railtwin_msg_AdhesionEstimate* e) {
  printf("{");
  PrintUint("vehicle_id", e->vehicle_id, 1);
  PrintUint("axle_index", e->axle_index, 0);
  PrintDouble("time_s", e->time_s, 0);
  PrintUint("sequence_number", e->sequence_number, 0);
  PrintInt("step_index", e->step_index, 0);
  PrintDouble("mu_used", e->mu_used, 0);
  PrintDouble("mu_max", e->mu_max, 0);
  PrintDouble("mu_max_std", e->mu_max_std, 0);
  PrintDouble("creep_opt", e->creep_opt, 0);
  PrintDouble("creep_opt_std", e->creep_opt_std, 0);
  printf(",\"polach\":{");
  const struct railtwin_msg_PolachParams* p = &e->polach;
  PrintDouble("mu0", p->mu0, 1);
  PrintDouble("mu0_std", p->mu0_std, 0);
  PrintDouble("A", p->A, 0);
  PrintDouble("A_std", p->A_std, 0);
  PrintDouble("B_spm", p->B_spm, 0);
  PrintDouble("B_std_spm", p->B_std_spm, 0);
  PrintDouble("kA", p->kA, 0);
  PrintDouble("kA_std", p->kA_std, 0);
  PrintDouble("kS", p->kS, 0);
  PrintDouble("kS_std", p->kS_std, 0);
  printf("}");
  PrintEnum("condition", kRailCondition, COUNT_OF(kRailCondition), (int)e->condition, 0);
  PrintDouble("condition_confidence", e->condition_confidence, 0);
  PrintEnum("health", kEstimatorHealth, COUNT_OF(kEstimatorHealth), (int)e->health, 0);
  PrintUint("samples_used", e->samples_used, 0);
  PrintDouble("residual_rms", e->residual_rms, 0);
  PrintUint("line_id", e->line_id, 0);
  PrintDouble("position_m", e->position_m, 0);
  PrintEnum("direction", kTravelDirection, COUNT_OF(kTravelDirection), (int)e->direction, 0);
  PrintEnum("position_source", kPositionSource, COUNT_OF(kPositionSource), (int)e->position_source,
            0);
  PrintDouble("position_std_m", e->position_std_m, 0);
  PrintDouble("speed_mps", e->speed_mps, 0);
  printf("}\n");
}

static void PrintHeartbeat(const railtwin_msg_Heartbeat* h) {
  printf("{");
  PrintUint("vehicle_id", h->vehicle_id, 1);
  PrintString("service", h->service, 0);
  PrintUint("sequence_number", h->sequence_number, 0);
  PrintEnum("state", kServiceState, COUNT_OF(kServiceState), (int)h->state, 0);
  PrintDouble("uptime_s", h->uptime_s, 0);
  PrintDouble("period_s", h->period_s, 0);
  PrintUint("samples_received", h->samples_received, 0);
  PrintUint("samples_rejected", h->samples_rejected, 0);
  PrintUint("samples_published", h->samples_published, 0);
  PrintUint("deadline_misses", h->deadline_misses, 0);
  PrintString("detail", h->detail, 0);
  PrintUint("sequence_gaps", h->sequence_gaps, 0);
  PrintUint("rival_samples", h->rival_samples, 0);
  printf("}\n");
}

static void PrintVehicleState(const railtwin_msg_VehicleState* v) {
  printf("{");
  PrintUint("vehicle_id", v->vehicle_id, 1);
  PrintDouble("time_s", v->time_s, 0);
  PrintUint("sequence_number", v->sequence_number, 0);
  PrintInt("step_index", v->step_index, 0);
  PrintDouble("speed_mps", v->speed_mps, 0);
  PrintDouble("position_m", v->position_m, 0);
  PrintDouble("acceleration_mps2", v->acceleration_mps2, 0);
  printf(",\"wheelsets\":[");
  for (uint32_t i = 0; i < v->wheelsets._length; ++i) {
    const struct railtwin_msg_WheelsetState* w = &v->wheelsets._buffer[i];
    printf("%s{", i == 0 ? "" : ",");
    PrintUint("axle_index", w->axle_index, 1);
    PrintDouble("lateral_displacement_m", w->lateral_displacement_m, 0);
    PrintDouble("yaw_rad", w->yaw_rad, 0);
    PrintDouble("wheel_speed_radps", w->wheel_speed_radps, 0);
    PrintDouble("mu_max", w->mu_max, 0);
    PrintDouble("creep_opt", w->creep_opt, 0);
    printf("}");
  }
  printf("],\"wheels\":[");
  for (uint32_t i = 0; i < v->wheels._length; ++i) {
    const struct railtwin_msg_WheelContact* w = &v->wheels._buffer[i];
    printf("%s{", i == 0 ? "" : ",");
    PrintUint("axle_index", w->axle_index, 1);
    PrintUint("side", w->side, 0);
    PrintDouble("creepage_x", w->creepage_x, 0);
    PrintDouble("creepage_y", w->creepage_y, 0);
    PrintDouble("spin_1pm", w->spin_1pm, 0);
    PrintDouble("creep_force_x_N", w->creep_force_x_N, 0);
    PrintDouble("creep_force_y_N", w->creep_force_y_N, 0);
    PrintDouble("normal_load_N", w->normal_load_N, 0);
    printf("}");
  }
  printf("],\"steering_angle_rad\":[");
  for (uint32_t i = 0; i < v->steering_angle_rad._length; ++i) {
    printf("%s%.16e", i == 0 ? "" : ",", v->steering_angle_rad._buffer[i]);
  }
  printf("]");
  PrintUint("line_id", v->line_id, 0);
  PrintEnum("direction", kTravelDirection, COUNT_OF(kTravelDirection), (int)v->direction, 0);
  printf("}\n");
}

struct TopicKind {
  const char* name;  // short name, the topic is railtwin/<name>
  const dds_topic_descriptor_t* descriptor;
  bool latched;
  void (*print)(const void* sample);
};

static void PrintEstimateAny(const void* s) { PrintEstimate(s); }
static void PrintHeartbeatAny(const void* s) { PrintHeartbeat(s); }
static void PrintVehicleStateAny(const void* s) { PrintVehicleState(s); }

static const struct TopicKind kTopics[] = {
    {"adhesion_estimate", &railtwin_msg_AdhesionEstimate_desc, true, PrintEstimateAny},
    {"heartbeat", &railtwin_msg_Heartbeat_desc, true, PrintHeartbeatAny},
    {"vehicle_state", &railtwin_msg_VehicleState_desc, false, PrintVehicleStateAny},
};

static int Usage(const char* why) {
  fprintf(stderr,
          "railtwin-cyclone-reader: %s\nusage: railtwin-cyclone-reader --domain D --topic "
          "adhesion_estimate|heartbeat|vehicle_state [--count N] [--timeout S] [--volatile]\n",
          why);
  return 2;
}

int main(int argc, char** argv) {
  long domain = -1;
  long long count = 0;
  double timeout_s = 10.0;
  bool force_volatile = false;
  const struct TopicKind* kind = NULL;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    char* end = NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      printf(
          "railtwin-cyclone-reader --domain D --topic adhesion_estimate|heartbeat|vehicle_state\n"
          "                        [--count N] [--timeout S] [--volatile]\n"
          "Prints every sample of railtwin/<topic> (Cyclone DDS, simple discovery) as one JSON\n"
          "line, as railtwin-monitor --format json. RELIABLE, KEEP_ALL, TRANSIENT_LOCAL for the\n"
          "latched topics unless --volatile. --timeout default 10 s.\n"
          "Exit codes: 0 ok, 2 bad usage, 3 DDS failure, 4 --count not reached by --timeout.\n");
      return 0;
    }
    if (strcmp(a, "--volatile") == 0) {
      force_volatile = true;
      continue;
    }
    if (v == NULL) return Usage("an option without its value");
    ++i;
    if (strcmp(a, "--domain") == 0) {
      domain = strtol(v, &end, 10);
      if (*end != '\0' || domain < 0 || domain > 232) return Usage("--domain: expected 0..232");
    } else if (strcmp(a, "--count") == 0) {
      count = strtoll(v, &end, 10);
      if (*end != '\0' || count < 0) return Usage("--count: expected a count >= 0");
    } else if (strcmp(a, "--timeout") == 0) {
      timeout_s = strtod(v, &end);
      if (*end != '\0' || !(timeout_s > 0.0)) return Usage("--timeout: expected seconds > 0");
    } else if (strcmp(a, "--topic") == 0) {
      for (size_t k = 0; k < COUNT_OF(kTopics); ++k) {
        if (strcmp(v, kTopics[k].name) == 0) kind = &kTopics[k];
      }
      if (kind == NULL)
        return Usage("--topic: expected adhesion_estimate, heartbeat or vehicle_state");
    } else {
      return Usage("unknown option");
    }
  }
  if (domain < 0 || kind == NULL) return Usage("--domain and --topic are required");
  signal(SIGTERM, OnSignal);
  signal(SIGINT, OnSignal);

  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(participant));
    return 3;
  }
  char topic_name[64];
  snprintf(topic_name, sizeof topic_name, "railtwin/%s", kind->name);
  const dds_entity_t topic =
      dds_create_topic(participant, kind->descriptor, topic_name, NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, kind->latched && !force_volatile ? DDS_DURABILITY_TRANSIENT_LOCAL
                                                            : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || reader < 0) {
    fprintf(stderr, "dds_create_topic/reader: %s\n", dds_strretcode(topic < 0 ? topic : reader));
    dds_delete(participant);
    return 3;
  }
  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t readcond = dds_create_readcondition(reader, DDS_ANY_STATE);
  dds_waitset_attach(waitset, readcond, reader);

  enum { kBatch = 16 };
  void* samples[kBatch] = {NULL};
  dds_sample_info_t infos[kBatch];
  long long received = 0;
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  while (!stop_requested && (count == 0 || received < count) && dds_time() < deadline) {
    dds_waitset_wait_until(
        waitset, NULL, 0,
        dds_time() + DDS_MSECS(100) < deadline ? dds_time() + DDS_MSECS(100) : deadline);
    for (;;) {
      const dds_return_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;
        kind->print(samples[k]);
        ++received;
      }
      dds_return_loan(reader, samples, n);
      fflush(stdout);
    }
  }
  fflush(stdout);
  fprintf(stderr, "railtwin-cyclone-reader: %lld samples of %s\n", received, topic_name);
  dds_delete(participant);
  return (count > 0 && received < count) ? 4 : 0;
}
