# Kubernetes Indexed Job: JOB_COMPLETION_INDEX selects the shard. The image holds prtlight and
# the scene; /out is a shared volume where a follow-up job runs `prtlight merge`.
apiVersion: batch/v1
kind: Job
metadata:
  name: prtlight-bake
spec:
  completions: 16
  parallelism: 16
  completionMode: Indexed
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: bake
          image: your-registry/prtlight:latest
          command: ["sh", "-c", "prtlight bake /scene/scene.json --shard ${JOB_COMPLETION_INDEX}/16 -o /out/volume.${JOB_COMPLETION_INDEX}.vol"]
          volumeMounts:
            - {name: out, mountPath: /out}
            - {name: scene, mountPath: /scene}
      volumes:
        - name: out
          persistentVolumeClaim: {claimName: prtlight-shards}
        - name: scene
          configMap: {name: prtlight-scene}
