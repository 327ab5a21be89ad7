// railtwin-cyclone-writer: publishes railtwin topics with Eclipse Cyclone DDS (C types generated
// from idl/railtwin.idl by Cyclone's idlc), QoS as docs/topics.md states for each topic.
//
//   railtwin-cyclone-writer --domain D --axle-states FILE [--readers N] [--timeout S]
//     railtwin/axle_state (sensor class: RELIABLE, VOLATILE, KEEP_LAST 512). FILE has one
//     AxleState per line, whitespace separated, in IDL order: vehicle_id axle_index axle_count
//     time_s sequence_number step_index wheel_speed_radps torque_Nm has_rotor_speed
//     rotor_speed_radps has_reference_speed reference_speed_mps (doubles in any strtod form,
//     hexadecimal floating point for exact values; booleans 0/1). Waits for N matched readers,
//     writes every line in order and waits until they acknowledged all.
//   railtwin-cyclone-writer --domain D --estimate VEHICLE [--linger S]
//     one AdhesionEstimate of VEHICLE (axle 0, mu_max 0.123, health ESTIMATOR_OK) on
//     railtwin/adhesion_estimate (latched class: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1), then
//     stays S seconds (default 3) so that late joiners get it, and reports on stderr how many
//     readers ever matched ("matched readers: N").
//
// Exit 0 done, 2 bad usage or bad input (the line is named), 3 DDS failure, 4 the readers did
// not match or acknowledge within --timeout (default 10 s).
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "railtwin.h"

static int Usage(const char* why) {
  fprintf(stderr,
          "railtwin-cyclone-writer: %s\nusage: railtwin-cyclone-writer --domain D "
          "(--axle-states FILE [--readers N] [--timeout S] | --estimate VEHICLE [--linger S])\n",
          why);
  return 2;
}

static dds_entity_t Writer(dds_entity_t participant, const dds_topic_descriptor_t* descriptor,
                           const char* name, bool latched) {
  const dds_entity_t topic = dds_create_topic(participant, descriptor, name, NULL, NULL);
  if (topic < 0) return topic;
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, latched ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, latched ? 1 : 512);
  const dds_entity_t writer = dds_create_writer(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  return writer;
}

static bool WaitForReaders(dds_entity_t writer, uint32_t readers, dds_time_t deadline) {
  dds_publication_matched_status_t status;
  while (dds_time() < deadline) {
    if (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK &&
        status.current_count >= readers) {
      return true;
    }
    dds_sleepfor(DDS_MSECS(20));
  }
  return false;
}

static int WriteAxleStates(dds_entity_t participant, const char* path, uint32_t readers,
                           double timeout_s) {
  FILE* in = fopen(path, "r");
  if (in == NULL) {
    fprintf(stderr, "railtwin-cyclone-writer: --axle-states: cannot open %s\n", path);
    return 2;
  }
  const dds_entity_t writer =
      Writer(participant, &railtwin_msg_AxleState_desc, "railtwin/axle_state", false);
  if (writer < 0) {
    fprintf(stderr, "dds_create_writer: %s\n", dds_strretcode(writer));
    fclose(in);
    return 3;
  }
  const dds_duration_t timeout = (dds_duration_t)(timeout_s * 1e9);
  if (!WaitForReaders(writer, readers, dds_time() + timeout)) {
    fprintf(stderr, "railtwin-cyclone-writer: %u readers not matched within %g s\n", readers,
            timeout_s);
    fclose(in);
    return 4;
  }
  char line[1024];
  long line_number = 0;
  long written = 0;
  while (fgets(line, sizeof line, in) != NULL) {
    ++line_number;
    railtwin_msg_AxleState s;
    memset(&s, 0, sizeof s);
    unsigned vehicle = 0, axle = 0, axle_count = 0, has_rotor = 0, has_reference = 0;
    char t[64], w[64], q[64], r[64], v[64];
    uint64_t sequence = 0;
    int64_t step = 0;
    const int fields =
        sscanf(line, "%u %u %u %63s %" SCNu64 " %" SCNd64 " %63s %63s %u %63s %u %63s", &vehicle,
               &axle, &axle_count, t, &sequence, &step, w, q, &has_rotor, r, &has_reference, v);
    if (fields != 12 || axle > 0xffff || axle_count > 0xffff) {
      fprintf(stderr, "railtwin-cyclone-writer: %s line %ld: expected 12 AxleState fields\n", path,
              line_number);
      fclose(in);
      return 2;
    }
    const char* numbers[] = {t, w, q, r, v};
    double parsed[5];
    for (int n = 0; n < 5; ++n) {
      char* end = NULL;
      parsed[n] = strtod(numbers[n], &end);
      if (*end != '\0') {
        fprintf(stderr, "railtwin-cyclone-writer: %s line %ld: '%s' is not a number\n", path,
                line_number, numbers[n]);
        fclose(in);
        return 2;
      }
    }
    s.vehicle_id = vehicle;
    s.axle_index = (uint16_t)axle;
    s.axle_count = (uint16_t)axle_count;
    s.time_s = parsed[0];
    s.sequence_number = sequence;
    s.step_index = step;
    s.wheel_speed_radps = parsed[1];
    s.torque_Nm = parsed[2];
    s.has_rotor_speed = has_rotor != 0;
    s.rotor_speed_radps = parsed[3];
    s.has_reference_speed = has_reference != 0;
    s.reference_speed_mps = parsed[4];
    const dds_return_t rc = dds_write(writer, &s);
    if (rc != DDS_RETCODE_OK) {
      fprintf(stderr, "dds_write (line %ld): %s\n", line_number, dds_strretcode(rc));
      fclose(in);
      return 3;
    }
    ++written;
    // Bounded lead over the readers: KEEP_LAST 512 must not overwrite what they have not read.
    if (written % 256 == 0 && dds_wait_for_acks(writer, timeout) != DDS_RETCODE_OK) {
      fprintf(stderr, "railtwin-cyclone-writer: not acknowledged within %g s\n", timeout_s);
      fclose(in);
      return 4;
    }
  }
  fclose(in);
  if (dds_wait_for_acks(writer, timeout) != DDS_RETCODE_OK) {
    fprintf(stderr, "railtwin-cyclone-writer: not acknowledged within %g s\n", timeout_s);
    return 4;
  }
  fprintf(stderr, "railtwin-cyclone-writer: %ld axle states written\n", written);
  return 0;
}

static int WriteEstimate(dds_entity_t participant, uint32_t vehicle, double linger_s) {
  const dds_entity_t writer =
      Writer(participant, &railtwin_msg_AdhesionEstimate_desc, "railtwin/adhesion_estimate", true);
  if (writer < 0) {
    fprintf(stderr, "dds_create_writer: %s\n", dds_strretcode(writer));
    return 3;
  }
  railtwin_msg_AdhesionEstimate e;
  memset(&e, 0, sizeof e);
  e.vehicle_id = vehicle;
  e.axle_index = 0;
  e.sequence_number = 1;
  e.step_index = -1;
  e.mu_max = 0.123;
  e.health = railtwin_msg_ESTIMATOR_OK;
  const dds_return_t rc = dds_write(writer, &e);
  if (rc != DDS_RETCODE_OK) {
    fprintf(stderr, "dds_write: %s\n", dds_strretcode(rc));
    return 3;
  }
  fprintf(stderr, "railtwin-cyclone-writer: estimate of vehicle %u written\n", vehicle);
  dds_sleepfor((dds_duration_t)(linger_s * 1e9));
  // Every reader that ever matched, so that a read-only edge shows as 0.
  dds_publication_matched_status_t status;
  if (dds_get_publication_matched_status(writer, &status) == DDS_RETCODE_OK) {
    fprintf(stderr, "railtwin-cyclone-writer: matched readers: %u\n", status.total_count);
  }
  return 0;
}

int main(int argc, char** argv) {
  long domain = -1;
  const char* axle_states = NULL;
  long long estimate_vehicle = -1;
  unsigned long readers = 1;
  double timeout_s = 10.0;
  double linger_s = 3.0;
  for (int i = 1; i < argc; i += 2) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : NULL;
    char* end = NULL;
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
      printf(
          "railtwin-cyclone-writer --domain D --axle-states FILE [--readers N] [--timeout S]\n"
          "railtwin-cyclone-writer --domain D --estimate VEHICLE [--linger S]\n"
          "Publishes railtwin/axle_state from FILE (one AxleState per line, the IDL's fields in\n"
          "order, doubles in any strtod form) once N readers matched, or one latched\n"
          "AdhesionEstimate of VEHICLE. Cyclone DDS, simple discovery.\n"
          "Exit codes: 0 ok, 2 bad usage or input, 3 DDS failure, 4 readers not matched or not\n"
          "acknowledged within --timeout (default 10 s).\n");
      return 0;
    }
    if (v == NULL) return Usage("an option without its value");
    if (strcmp(a, "--domain") == 0) {
      domain = strtol(v, &end, 10);
      if (*end != '\0' || domain < 0 || domain > 232) return Usage("--domain: expected 0..232");
    } else if (strcmp(a, "--axle-states") == 0) {
      axle_states = v;
    } else if (strcmp(a, "--estimate") == 0) {
      estimate_vehicle = strtoll(v, &end, 10);
      if (*end != '\0' || estimate_vehicle < 1 || estimate_vehicle > 0xffffffffLL)
        return Usage("--estimate: expected a vehicle id >= 1");
    } else if (strcmp(a, "--readers") == 0) {
      readers = strtoul(v, &end, 10);
      if (*end != '\0' || readers > 1000) return Usage("--readers: expected 0..1000");
    } else if (strcmp(a, "--timeout") == 0) {
      timeout_s = strtod(v, &end);
      if (*end != '\0' || !(timeout_s > 0.0)) return Usage("--timeout: expected seconds > 0");
    } else if (strcmp(a, "--linger") == 0) {
      linger_s = strtod(v, &end);
      if (*end != '\0' || !(linger_s >= 0.0)) return Usage("--linger: expected seconds >= 0");
    } else {
      return Usage("unknown option");
    }
  }
  if (domain < 0 || (axle_states == NULL) == (estimate_vehicle < 0)) {
    return Usage("--domain and one of --axle-states, --estimate are required");
  }
  const dds_entity_t participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
  if (participant < 0) {
    fprintf(stderr, "dds_create_participant: %s\n", dds_strretcode(participant));
    return 3;
  }
  const int rc = axle_states != NULL
                     ? WriteAxleStates(participant, axle_states, (uint32_t)readers, timeout_s)
                     : WriteEstimate(participant, (uint32_t)estimate_vehicle, linger_s);
  dds_delete(participant);
  return rc;
}
