# riskstl on Kubernetes: an Indexed Job runs one shard of an experiment (KIND=experiment)
# or of a δ sweep (KIND=sweep) per completion index (JOB_COMPLETION_INDEX = K of
# SHARDS = M), all writing to one shared volume, and a merge Job waits until every shard
# file is there, then merges (docs/scale-out.md).
#
#   kubectl apply -f deploy/k8s/riskstl-indexed-job.yaml
#   kubectl wait --for=condition=complete job/riskstl-merge --timeout=24h
#   kubectl logs job/riskstl-merge          # the merged summary (JSON)
#
# Edit before applying: the image (deploy/k8s/Dockerfile builds one), KIND (and for a
# sweep DEFINITION and DELTAS), the scenario, RUNS, SEED, SHARDS (= completions of
# riskstl-shards) and parallelism, and the storage class of the volume (it must be
# ReadWriteMany: every pod mounts it).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: riskstl-data
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
---
apiVersion: v1
kind: ConfigMap
metadata:
  name: riskstl-experiment
data:
  KIND: "experiment"       # or "sweep" (then DEFINITION and DELTAS are used)
  DEFINITION: "avoid"      # sweep only: the risk-bounded definition swept
  DELTAS: "0.01,0.05,0.1"  # sweep only: the risk bounds
  SCENARIO: "paper"        # a preset name, or a path on the volume, e.g. /data/scenario.json
  RUNS: "10000"
  SEED: "1"
  SHARDS: "100"            # must equal spec.completions of riskstl-shards
  OUT: "/data/paper-1"
---
apiVersion: batch/v1
kind: Job
metadata:
  name: riskstl-shards
spec:
  completionMode: Indexed
  completions: 100         # = SHARDS
  parallelism: 100         # pods at a time
  backoffLimitPerIndex: 2  # a failed shard is retried on its own (Kubernetes >= 1.29)
  maxFailedIndexes: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: riskstl:0.1.0
          envFrom:
            - configMapRef:
                name: riskstl-experiment
          env:
            - name: RAYON_NUM_THREADS
              value: "1"
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mkdir -p "$OUT/shards" &&
              if [ "$KIND" = sweep ];
              then set -- sweep "$SCENARIO" --definition "$DEFINITION" --deltas "$DELTAS";
              else set -- experiment "$SCENARIO"; fi &&
              exec riskstl "$@" --runs "$RUNS" --seed "$SEED"
              --shard "$JOB_COMPLETION_INDEX/$SHARDS" --out "$OUT/shards" --quiet
          resources:
            requests: {cpu: "1", memory: "256Mi"}
            limits: {memory: "1Gi"}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: riskstl-data}
---
apiVersion: batch/v1
kind: Job
metadata:
  name: riskstl-merge
spec:
  backoffLimit: 2
  activeDeadlineSeconds: 86400
  template:
    spec:
      restartPolicy: Never
      initContainers:
        # Shard files appear only when complete (written to a temporary file, then
        # renamed), so waiting for SHARDS of them waits for the whole Indexed Job.
        - name: wait-for-shards
          image: riskstl:0.1.0
          envFrom:
            - configMapRef:
                name: riskstl-experiment
          command: ["/bin/sh", "-c"]
          args:
            - >-
              p=shard; [ "$KIND" = sweep ] && p=sweep-shard;
              until [ "$(ls "$OUT"/shards/"$p"-*-of-"$SHARDS".jsonl 2>/dev/null | wc -l)" -ge "$SHARDS" ];
              do sleep 10; done
          volumeMounts:
            - {name: data, mountPath: /data}
      containers:
        - name: merge
          image: riskstl:0.1.0
          envFrom:
            - configMapRef:
                name: riskstl-experiment
          command: ["/bin/sh", "-c"]
          args:
            - >-
              p=shard; [ "$KIND" = sweep ] && p=sweep-shard;
              exec riskstl merge "$OUT"/shards/"$p"-*-of-"$SHARDS".jsonl --out "$OUT/merged"
          resources:
            requests: {cpu: "1", memory: "256Mi"}
            limits: {memory: "1Gi"}
          volumeMounts:
            - {name: data, mountPath: /data}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: riskstl-data}
