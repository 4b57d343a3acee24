# Merge the 8 shards of k8s-bake-job.yaml into /work/out (apply once that Job is complete).
apiVersion: batch/v1
kind: Job
metadata:
  name: fiberlut-merge
spec:
  backoffLimit: 1
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/fiberlut:0.1.0
          command:
            - sh
            - -c
            - exec fiberlut merge $(seq -f '/work/shards/shard-%g-of-8.fls' 0 7) --out /work/out
          volumeMounts:
            - name: work
              mountPath: /work
      volumes:
        - name: work
          persistentVolumeClaim:
            claimName: fiberlut-work
