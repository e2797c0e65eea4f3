/* A ROS 2 robot, or ROS 2 tool, as plain Cyclone DDS C: the test probe of heed's
 * ROS 2 bridge (tests/twin/ros2_*_test.sh). Written against the ROS 2 wire types
 * (core/idl/ros2.idl, compiled by idlc), not against heed's C++ side; nothing of
 * heed is linked. Every mode uses the Cyclone XML given (heed's loopback file).
 *
 *   ros2_probe joints DOMAIN XML RATE_HZ COUNT AGE_S NAME=POS...
 *       a sensor driver: publishes COUNT sensor_msgs/JointState on rt/joint_states,
 *       best effort, volatile, keep last 5, at RATE_HZ once a subscriber matched
 *       (10 s at most), the joints in the order given, velocity empty, effort NaN,
 *       header.stamp = this host's clock minus AGE_S. POS may be "nan".
 *   ros2_probe capture DOMAIN XML OUTDIR TIMEOUT_S
 *       a ROS 2 tool: subscribes to rt/joint_states, rt/tf (reliable, volatile) and
 *       rt/robot_description (reliable, transient local) and writes the first sample
 *       of each as OUTDIR/<name>.cdr (the serialized bytes as Cyclone received them,
 *       4-byte encapsulation header included) and OUTDIR/<name>.json (decoded with
 *       the ROS 2 types; robot_description as OUTDIR/robot_description.txt).
 *       Exit 0 when all three arrived within TIMEOUT_S, 1 otherwise.
 *   ros2_probe replay DOMAIN XML FILE RATE_HZ COUNT
 *       publishes the serialized JointState in FILE (as another serialiser wrote it)
 *       on rt/joint_states, best effort, COUNT times at RATE_HZ once a subscriber
 *       matched; Cyclone does not decode it on this side.
 *   ros2_probe trajectories DOMAIN XML TOPIC OUTDIR SECONDS
 *       a joint_trajectory_controller's subscription: reads trajectory_msgs/
 *       JointTrajectory on TOPIC (the DDS name, "rt/..."; reliable, volatile, keep
 *       last 100) for SECONDS and writes each sample's bytes as OUTDIR/traj-N.cdr,
 *       N from 0 in arrival order, and the arrival time (host clock, ns) of each as
 *       a line of OUTDIR/arrivals.txt. Exit 0 when at least one arrived.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "ros2.h"

static int fail(const char *what, dds_return_t rc) {
  fprintf(stderr, "ros2_probe: %s: %s\n", what, rc < 0 ? dds_strretcode(rc) : "failed");
  return 1;
}

static char *read_file(const char *path, size_t *size) {
  FILE *f = fopen(path, "rb");
  if (!f) return NULL;
  fseek(f, 0, SEEK_END);
  const long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  char *buf = malloc((size_t)n + 1);
  if (fread(buf, 1, (size_t)n, f) != (size_t)n) {
    fclose(f);
    free(buf);
    return NULL;
  }
  fclose(f);
  buf[n] = 0;
  *size = (size_t)n;
  return buf;
}

static dds_entity_t participant(const char *domain_arg, const char *xml_path) {
  size_t size = 0;
  char *xml = read_file(xml_path, &size);
  if (!xml) {
    fprintf(stderr, "ros2_probe: cannot read %s\n", xml_path);
    return -1;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(domain_arg);
  const dds_entity_t d = dds_create_domain(domain, xml);
  free(xml);
  if (d < 0) return d;
  return dds_create_participant(domain, NULL, NULL);
}

static dds_qos_t *qos(int reliable, int transient, int depth) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_SECS(1));
  dds_qset_durability(q, transient ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  return q;
}

static int wait_for_subscriber(dds_entity_t writer) {
  for (int i = 0; i < 1000; ++i) {
    dds_publication_matched_status_t st;
    if (dds_get_publication_matched_status(writer, &st) >= 0 && st.current_count > 0) return 1;
    dds_sleepfor(DDS_MSECS(10));
  }
  return 0;
}

static void print_double(FILE *f, double v) {
  if (isnan(v)) fputs("null", f);
  else fprintf(f, "%.17g", v);
}

static int joints(int argc, char **argv) {
  if (argc < 8) return fail("joints DOMAIN XML RATE_HZ COUNT AGE_S NAME=POS...", 0);
  const double rate = atof(argv[4]);
  const int count = atoi(argv[5]);
  const double age = atof(argv[6]);
  const uint32_t n = (uint32_t)(argc - 7);
  const dds_entity_t p = participant(argv[2], argv[3]);
  if (p < 0) return fail("participant", p);
  const dds_entity_t t = dds_create_topic(p, &sensor_msgs_msg_dds__JointState__desc, "rt/joint_states", NULL, NULL);
  if (t < 0) return fail("topic", t);
  dds_qos_t *q = qos(0, 0, 5);
  const dds_entity_t w = dds_create_writer(p, t, q, NULL);
  dds_delete_qos(q);
  if (w < 0) return fail("writer", w);

  char **names = calloc(n, sizeof *names);
  double *position = calloc(n, sizeof *position);
  double *effort = calloc(n, sizeof *effort);
  for (uint32_t i = 0; i < n; ++i) {
    char *arg = argv[7 + i];
    char *eq = strchr(arg, '=');
    if (!eq) return fail("a joint is NAME=POS", 0);
    *eq = 0;
    names[i] = arg;
    position[i] = strtod(eq + 1, NULL);
    effort[i] = NAN;
  }
  if (!wait_for_subscriber(w)) return fail("no subscriber of rt/joint_states within 10 s", 0);
  sensor_msgs_msg_dds__JointState_ m;
  memset(&m, 0, sizeof m);
  m.header.frame_id = "";
  m.name._buffer = names;
  m.name._length = m.name._maximum = n;
  m.position._buffer = position;
  m.position._length = m.position._maximum = n;
  m.effort._buffer = effort;
  m.effort._length = m.effort._maximum = n;
  for (int k = 0; k < count; ++k) {
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    const double stamp = (double)now.tv_sec + 1e-9 * (double)now.tv_nsec - age;
    m.header.stamp.sec = (int32_t)floor(stamp);
    m.header.stamp.nanosec = (uint32_t)((stamp - floor(stamp)) * 1e9);
    const dds_return_t rc = dds_write(w, &m);
    if (rc < 0) return fail("write", rc);
    dds_sleepfor((dds_duration_t)(1e9 / rate));
  }
  dds_sleepfor(DDS_MSECS(200));
  dds_delete(p);
  return 0;
}

/* The first sample of one reader: its bytes and its decoded form. */
struct capture {
  const char *topic;
  const char *name;
  const dds_topic_descriptor_t *desc;
  int transient;
  dds_entity_t reader;
  int done;
};

static void write_json(const struct capture *c, const void *sample, const char *dir) {
  char path[4096];
  if (c->desc == &std_msgs_msg_dds__String__desc) {
    snprintf(path, sizeof path, "%s/%s.txt", dir, c->name);
    FILE *f = fopen(path, "wb");
    const std_msgs_msg_dds__String_ *s = sample;
    fputs(s->data ? s->data : "", f);
    fclose(f);
    return;
  }
  snprintf(path, sizeof path, "%s/%s.json", dir, c->name);
  FILE *f = fopen(path, "w");
  if (c->desc == &sensor_msgs_msg_dds__JointState__desc) {
    const sensor_msgs_msg_dds__JointState_ *m = sample;
    fprintf(f, "{\"sec\":%d,\"nanosec\":%u,\"frame_id\":\"%s\",\"name\":[", m->header.stamp.sec,
            m->header.stamp.nanosec, m->header.frame_id ? m->header.frame_id : "");
    for (uint32_t i = 0; i < m->name._length; ++i) fprintf(f, "%s\"%s\"", i ? "," : "", m->name._buffer[i]);
    const dds_sequence_double *seqs[3] = {&m->position, &m->velocity, &m->effort};
    const char *keys[3] = {"position", "velocity", "effort"};
    for (int s = 0; s < 3; ++s) {
      fprintf(f, "],\"%s\":[", keys[s]);
      for (uint32_t i = 0; i < seqs[s]->_length; ++i) {
        if (i) fputc(',', f);
        print_double(f, seqs[s]->_buffer[i]);
      }
    }
    fputs("]}\n", f);
  } else {
    const tf2_msgs_msg_dds__TFMessage_ *m = sample;
    fputs("{\"transforms\":[", f);
    for (uint32_t i = 0; i < m->transforms._length; ++i) {
      const geometry_msgs_msg_dds__TransformStamped_ *t = &m->transforms._buffer[i];
      const double v[7] = {t->transform.translation.x, t->transform.translation.y, t->transform.translation.z,
                           t->transform.rotation.x,    t->transform.rotation.y,    t->transform.rotation.z,
                           t->transform.rotation.w};
      fprintf(f, "%s{\"sec\":%d,\"nanosec\":%u,\"frame_id\":\"%s\",\"child_frame_id\":\"%s\",\"transform\":[",
              i ? "," : "", t->header.stamp.sec, t->header.stamp.nanosec, t->header.frame_id, t->child_frame_id);
      for (int k = 0; k < 7; ++k) {
        if (k) fputc(',', f);
        print_double(f, v[k]);
      }
      fputs("]}", f);
    }
    fputs("]}\n", f);
  }
  fclose(f);
}

static int capture(int argc, char **argv) {
  if (argc < 6) return fail("capture DOMAIN XML OUTDIR TIMEOUT_S", 0);
  const char *dir = argv[4];
  const double timeout = atof(argv[5]);
  const dds_entity_t p = participant(argv[2], argv[3]);
  if (p < 0) return fail("participant", p);
  struct capture caps[3] = {
      {"rt/joint_states", "joint_states", &sensor_msgs_msg_dds__JointState__desc, 0, 0, 0},
      {"rt/tf", "tf", &tf2_msgs_msg_dds__TFMessage__desc, 0, 0, 0},
      {"rt/robot_description", "robot_description", &std_msgs_msg_dds__String__desc, 1, 0, 0},
  };
  for (int i = 0; i < 3; ++i) {
    const dds_entity_t t = dds_create_topic(p, caps[i].desc, caps[i].topic, NULL, NULL);
    if (t < 0) return fail(caps[i].topic, t);
    dds_qos_t *q = qos(1, caps[i].transient, caps[i].transient ? 1 : 10);
    caps[i].reader = dds_create_reader(p, t, q, NULL);
    dds_delete_qos(q);
    if (caps[i].reader < 0) return fail("reader", caps[i].reader);
  }
  const dds_time_t end = dds_time() + (dds_duration_t)(timeout * 1e9);
  int remaining = 3;
  while (remaining > 0 && dds_time() < end) {
    for (int i = 0; i < 3; ++i) {
      if (caps[i].done) continue;
      struct ddsi_serdata *sd = NULL;
      dds_sample_info_t info;
      if (dds_takecdr(caps[i].reader, &sd, 1, &info, DDS_ANY_STATE) != 1) continue;
      if (!info.valid_data) {
        ddsi_serdata_unref(sd);
        continue;
      }
      const uint32_t size = ddsi_serdata_size(sd);
      char *bytes = malloc(size);
      ddsi_serdata_to_ser(sd, 0, size, bytes);
      char path[4096];
      snprintf(path, sizeof path, "%s/%s.cdr", dir, caps[i].name);
      FILE *f = fopen(path, "wb");
      fwrite(bytes, 1, size, f);
      fclose(f);
      free(bytes);
      void *sample = dds_alloc(caps[i].desc->m_size);
      if (!ddsi_serdata_to_sample(sd, sample, NULL, NULL)) return fail("cannot decode a sample", 0);
      write_json(&caps[i], sample, dir);
      dds_sample_free(sample, caps[i].desc, DDS_FREE_ALL);
      ddsi_serdata_unref(sd);
      caps[i].done = 1;
      --remaining;
    }
    dds_sleepfor(DDS_MSECS(10));
  }
  for (int i = 0; i < 3; ++i)
    if (!caps[i].done) fprintf(stderr, "ros2_probe: nothing on %s within %g s\n", caps[i].topic, timeout);
  dds_delete(p);
  return remaining == 0 ? 0 : 1;
}

static int replay(int argc, char **argv) {
  if (argc < 7) return fail("replay DOMAIN XML FILE RATE_HZ COUNT", 0);
  size_t size = 0;
  char *bytes = read_file(argv[4], &size);
  if (!bytes) return fail("cannot read the serialized sample", 0);
  const double rate = atof(argv[5]);
  const int count = atoi(argv[6]);
  const dds_entity_t p = participant(argv[2], argv[3]);
  if (p < 0) return fail("participant", p);
  const dds_entity_t t = dds_create_topic(p, &sensor_msgs_msg_dds__JointState__desc, "rt/joint_states", NULL, NULL);
  dds_qos_t *q = qos(0, 0, 5);
  const dds_entity_t w = dds_create_writer(p, t, q, NULL);
  dds_delete_qos(q);
  if (w < 0) return fail("writer", w);
  /* The C API of this Cyclone has no call for a topic's sertype; a serdata carries
   * it. One local sample on a topic of its own (same type, so the same interned
   * sertype) yields it without writing anything on rt/joint_states. */
  const dds_entity_t own = dds_create_topic(p, &sensor_msgs_msg_dds__JointState__desc, "heed_probe/sertype", NULL, NULL);
  dds_qos_t *rq = qos(1, 0, 1);
  const dds_entity_t lw = dds_create_writer(p, own, rq, NULL);
  const dds_entity_t lr = dds_create_reader(p, own, rq, NULL);
  dds_delete_qos(rq);
  sensor_msgs_msg_dds__JointState_ dummy;
  memset(&dummy, 0, sizeof dummy);
  dummy.header.frame_id = "";
  if (dds_write(lw, &dummy) < 0) return fail("local write", 0);
  struct ddsi_serdata *local = NULL;
  dds_sample_info_t info;
  for (int i = 0; i < 500 && dds_takecdr(lr, &local, 1, &info, DDS_ANY_STATE) != 1; ++i) dds_sleepfor(DDS_MSECS(10));
  if (!local) return fail("no local sample for the sertype", 0);
  const struct ddsi_sertype *type = local->type;

  if (!wait_for_subscriber(w)) return fail("no subscriber of rt/joint_states within 10 s", 0);
  for (int k = 0; k < count; ++k) {
    ddsrt_iovec_t iov;
    iov.iov_base = bytes;
    iov.iov_len = (ddsrt_iov_len_t)size;
    struct ddsi_serdata *sd = ddsi_serdata_from_ser_iov(type, SDK_DATA, 1, &iov, size);
    if (!sd) return fail("Cyclone refused the serialized sample", 0);
    const dds_return_t rc = dds_writecdr(w, sd); /* takes the reference */
    if (rc < 0) return fail("writecdr", rc);
    dds_sleepfor((dds_duration_t)(1e9 / rate));
  }
  ddsi_serdata_unref(local);
  dds_sleepfor(DDS_MSECS(200));
  dds_delete(p);
  free(bytes);
  return 0;
}

static int trajectories(int argc, char **argv) {
  if (argc < 7) return fail("trajectories DOMAIN XML TOPIC OUTDIR SECONDS", 0);
  const char *topic = argv[4], *dir = argv[5];
  const double seconds = atof(argv[6]);
  const dds_entity_t p = participant(argv[2], argv[3]);
  if (p < 0) return fail("participant", p);
  const dds_entity_t t = dds_create_topic(p, &trajectory_msgs_msg_dds__JointTrajectory__desc, topic, NULL, NULL);
  if (t < 0) return fail(topic, t);
  dds_qos_t *q = qos(1, 0, 100);
  const dds_entity_t reader = dds_create_reader(p, t, q, NULL);
  dds_delete_qos(q);
  if (reader < 0) return fail("reader", reader);
  char path[4096];
  snprintf(path, sizeof path, "%s/arrivals.txt", dir);
  FILE *arrivals = fopen(path, "w");
  if (!arrivals) return fail("cannot write arrivals.txt", 0);
  const dds_time_t end = dds_time() + (dds_duration_t)(seconds * 1e9);
  int n = 0;
  while (dds_time() < end) {
    struct ddsi_serdata *sd = NULL;
    dds_sample_info_t info;
    if (dds_takecdr(reader, &sd, 1, &info, DDS_ANY_STATE) != 1) {
      dds_sleepfor(DDS_MSECS(1));
      continue;
    }
    if (info.valid_data) {
      const uint32_t size = ddsi_serdata_size(sd);
      char *bytes = malloc(size);
      ddsi_serdata_to_ser(sd, 0, size, bytes);
      snprintf(path, sizeof path, "%s/traj-%d.cdr", dir, n++);
      FILE *f = fopen(path, "wb");
      fwrite(bytes, 1, size, f);
      fclose(f);
      free(bytes);
      fprintf(arrivals, "%lld\n", (long long)dds_time());
    }
    ddsi_serdata_unref(sd);
  }
  fclose(arrivals);
  dds_delete(p);
  if (n == 0) fprintf(stderr, "ros2_probe: nothing on %s within %g s\n", topic, seconds);
  return n > 0 ? 0 : 1;
}

int main(int argc, char **argv) {
  if (argc >= 2 && strcmp(argv[1], "joints") == 0) return joints(argc, argv);
  if (argc >= 2 && strcmp(argv[1], "capture") == 0) return capture(argc, argv);
  if (argc >= 2 && strcmp(argv[1], "replay") == 0) return replay(argc, argv);
  if (argc >= 2 && strcmp(argv[1], "trajectories") == 0) return trajectories(argc, argv);
  fprintf(stderr, "usage: ros2_probe joints|capture|replay|trajectories ... (see the source)\n");
  return 2;
}
