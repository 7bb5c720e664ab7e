# Screen a layout as a Kubernetes Indexed Job: each pod screens its share
# of the index range (`--shard auto` reads JOB_COMPLETION_INDEX; --shards is
# the Job's completions) and writes JSON lines to a shared volume. Merge
# them when the Job completes:
#
#   kubectl apply -f examples/kubernetes/screen-job.yaml
#   mrr screen merge /shards/thesis-wrist-*.jsonl --format json > thesis-wrist.json
#
# The image is yours: any image with the `mrr` binary on its PATH.
apiVersion: batch/v1
kind: Job
metadata:
  name: mrr-screen
spec:
  completionMode: Indexed
  completions: 16
  parallelism: 16
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: screen
          image: mrr:latest
          command: ["/bin/sh", "-c"]
          args:
            - >-
              mrr screen --layout thesis-wrist --samples 512
              --shard auto --shards 16
              > /shards/thesis-wrist-$JOB_COMPLETION_INDEX.jsonl
          resources:
            requests:
              cpu: "2"
          volumeMounts:
            - name: shards
              mountPath: /shards
      volumes:
        - name: shards
          persistentVolumeClaim:
            claimName: mrr-shards
