# fiberlut bake as a Kubernetes Indexed Job: pod I bakes shard I of N (JOB_COMPLETION_INDEX is
# 0-based, like --shard) into a shared ReadWriteMany volume; then k8s-merge-job.yaml merges.
#
#   kubectl apply -f docs/distributed/k8s-bake-job.yaml
#   kubectl wait --for=condition=complete --timeout=24h job/fiberlut-bake
#   kubectl apply -f docs/distributed/k8s-merge-job.yaml
#
# The image holds the fiberlut binary at /usr/local/bin/fiberlut; the volume holds the manifest
# at /work/scene.toml. backoffLimitPerIndex (Kubernetes 1.29+; GA in 1.33) retries a failed
# shard alone: no shard depends on another.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: fiberlut-work
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 10Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: fiberlut-bake
spec:
  completionMode: Indexed
  completions: 8          # N: must match the /8 below
  parallelism: 8
  backoffLimitPerIndex: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: bake
          image: registry.example.com/fiberlut:0.1.0
          env:
            - name: RAYON_NUM_THREADS
              value: "4"
          command:
            - sh
            - -c
            - exec fiberlut bake /work/scene.toml --shard "${JOB_COMPLETION_INDEX}/8" --out /work/shards
          resources:
            requests:
              cpu: "4"
              memory: 2Gi
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: fiberlut-work
