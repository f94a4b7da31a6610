# Joins the shards of render-shards.yaml into the image, byte-identical to
# `texl render` on one machine. Apply it once that Job is complete:
#   kubectl wait --for=condition=complete --timeout=24h job/texl-render-shards
#   kubectl apply -f deploy/kubernetes/merge-job.yaml
# `texl merge` checks the shards (one render, each of the 8 once, none
# damaged) and fails naming the file at fault.
apiVersion: batch/v1
kind: Job
metadata:
  name: texl-merge
spec:
  completions: 1
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: texl
          image: registry.example.com/texl:latest
          command: ["texl", "merge", "/shared/shards", "-o", "/shared/image.png"]
          volumeMounts:
            - name: shared
              mountPath: /shared
      volumes:
        - name: shared
          persistentVolumeClaim:
            claimName: texl-shared
