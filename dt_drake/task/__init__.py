"""The learning task, below any simulator or env: what the policy observes (`observations`), how
its action becomes the CPG's drive (`actions`), what it is rewarded for (`rewards`) and the typed
env config that holds them (`config`).  Plain numpy and dataclasses: the gymnasium envs
(`dt_drake.envs`), the Diagram's PolicySystem and the hardware bridge all share them."""
