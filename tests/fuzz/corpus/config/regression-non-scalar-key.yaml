perception: {{frictioll, comüÿÿÿ¸¸¸ght: [0.5, null]}}
